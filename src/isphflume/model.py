"""The flume: particles + paddle + settings, and the projection step that advances them.

``Flume.step(dt)`` is the ISPH projection method of the paper (section 2, eqs. 6-10),
one method a stage, in the leapfrog (drift-kick-drift, Stormer-Verlet) form by default:

0. drift        r^{n+1/2} = r^n + dt/2 u^n, the paddle to its position at t + dt/2; the
                forces of stages 1-6 are taken there
1. neighbours   cell-linked search (cells of side 2h), pair kernel data
2. classify     once a step, into :class:`Regions`: free surface (div r + cone scan,
                sph.freesurface), splashes, dry walls, the outward normal, the band within
                a support of the surface, and the PPE's surface rows (p = 0 dx/2 beyond a
                surface particle, extrapolated from the fluid below; or the paper's p = 0
                on the particle)
3. predict      u* = u^n + dt (nu lap u^n + g) on fluid (eqs. 6, 18); walls take their
                prescribed velocity at t^{n+1}, dummies their wall's
4. source       -(rho/dt) div u* (eqs. 8, 16; by default kernel-gradient corrected,
                tr(L grad u*), sph.divergence), plus -rho det(grad u^n), so that u^{n+1}
                is divergence-free at the step's end, not at the midpoint
                (sph.divergence_free_at: the step then keeps the fluid's area to second
                order), plus a density-invariant relaxation when on
5. solve        one sparse matrix, Krylov solve warm-started from p^n: the consistent
                Laplacian (sph.consistent) or eq. 19
6. correct      u^{n+1} = u* - dt/rho grad p^{n+1} (eq. 9): the consistent gradient over
                the same neighbours as the Laplacian, or eq. 15 with its treatments
                (:func:`isphflume.sph.eq15.eq15_gradient`); a splash feels no pressure
                from the fluid, only its walls' (sph.splash, isphflume.splashes)
6b. reproject   sph.projection = "exact": GMRES on div(grad phi) itself removes the
                divergence u^{n+1} keeps (project_exactly; sph.projection_stop);
                sph.projection_passes > 1: one more V-cycle pass (Flume.reproject)
7. move         r^{n+1} = r^{n+1/2} + dt/2 u^{n+1} (or, with the forces at r^n,
                r^n + dt (u^n + u^{n+1})/2 or eq. 10's r^n + dt u^{n+1}), plus the Fickian shift
                (Lind et al. 2012), along the surface within a support of it; the paddle
                moves to its prescribed position at t^{n+1}; the wall guard when on

Every option is resolved when the flume is built (``Physics``, from the case's ``sph``
section and its ``scheme`` preset); whatever moves a particle other than the equations
of motion (shifting, the wall guard) is counted in ``Flume.corrections``.

Wall particles are unknowns of the same PPE, with Neumann rows (see sph.ppe) instead of
eq. 19: dp/dn = rho (g - a_wall) . n + rho/dt (u - u_wall) . n, u the fluid's normal
velocity carried to the wall line (sph.wall_flow = "wall") or each neighbour's own.

A step is a plain method over flat arrays: a test can build a Flume from ten particles.
The longer stages live in their own modules, each a function of the flume that its
method here calls: :mod:`.regions` (classify, :class:`Regions`), :mod:`.prediction`
(predict), :mod:`.ppe_source` (source), :mod:`.pressure_stage` (solve),
:mod:`.reprojection` (a further projection pass), :mod:`.motion` (move, drift),
:mod:`.shifting` (the shift), :mod:`.splashes` and :mod:`.guards` (the wall guard, the
box clamp); :mod:`.physics` holds :class:`Physics` and :mod:`.paddle` the paddle's
protocol.  Units: SI (m, s, kg, Pa).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np

from . import (
    guards,
    motion,
    ppe_source,
    prediction,
    pressure_stage,
    regions,
    reprojection,
    shifting,
    splashes,
)
from .absorber import Absorber
from .geometry import wall_normals
from .paddle import Paddle, PaddleAt
from .particles import DUMMY, FLUID, WALL, Particles
from .physics import Physics
from .prediction import FLUID_DET_MIN
from .regions import EXTRAPOLATION_MIN, SPLASH_NEIGHBOURS, WET_BELOW, Regions
from .shifting import SHIFT_BAND_DIV_R, SHIFT_CAP, SHIFT_COUNTED, SHIFT_WALL_GAP
from .sph import consistent as cs
from .sph.eq15 import eq15_gradient
from .sph.exact_pairs import ExactPairs
from .sph.kernel import lattice_stiffness, lattice_sum
from .sph.neighbours import NeighbourBuffers, find_neighbours
from .sph.pressure_solver import PressureSolver
from .sph.timestep import max_speed, time_step


@dataclass
class StepInfo:
    """What one step did: its dt (s), the PPE solve, the free surface, stage timings (s)."""

    dt: float
    ppe_iterations: int
    ppe_residual: float
    amg_rebuilt: bool
    n_free_surface: int
    timings: dict[str, float]
    projection_iterations: int = 0  # the exact projection's GMRES iterations (sph.projection)


@dataclass
class Flume:
    """Particles, an optional paddle and the physics; ``step`` advances them by dt."""

    particles: Particles
    physics: Physics
    solver: PressureSolver = field(default_factory=PressureSolver)
    paddle: Paddle | None = None
    # a damping zone before the end wall (isphflume.absorber; counted as "absorber")
    absorber: Absorber | None = None
    time: float = 0.0
    steps: int = 0
    accel_max: float = 0.0  # largest fluid acceleration of the last step, m/s^2
    paddle_work: float = 0.0  # work the paddle's pressure did on the fluid, J/m
    # what moved particles other than the equations of motion, counted over the run
    # (particle-steps): the wall put-back and the box clamp (sph.wall_guard), and the
    # shifting (sph.shifting)
    corrections: dict = field(
        default_factory=lambda: {"wall_putback": 0, "box_clamp": 0, "shifting": 0}
    )

    def __post_init__(self) -> None:
        pa = self.particles
        if self.absorber is not None:
            self.corrections.setdefault("absorber", 0)
        ph = self.physics
        if ph.shift_wall_hold and ph.shifting > 0 and ph.gradient == "consistent":
            self.corrections.setdefault("shift_wall_hold", 0)
        self.fluid = pa.kind == FLUID
        self.active = pa.kind != DUMMY
        self.vol = np.full(pa.n, self.physics.dx**2)
        self.unknown = np.full(pa.n, -1, dtype=np.int64)
        self.unknown[self.active] = np.arange(int(self.active.sum()))
        self.skip_viscous = (
            pa.kind != FLUID if self.physics.wall_slip == "free-slip" else np.zeros(pa.n, bool)
        )
        self._x0_moving = pa.x[pa.moving].copy()
        # the box the walls enclose (wall particles sit dx/2 outside it), m
        w = pa.kind == WALL
        half = 0.5 * self.physics.dx
        self.box = (
            (float(pa.x[w].min()) + half, float(pa.x[w].max()) - half, float(pa.z[w].min()) + half)
            if w.any()
            else (-np.inf, np.inf, -np.inf)
        )
        # dummies and the wall particle each stands for
        self.dummy = np.flatnonzero(pa.kind == DUMMY)
        self.dummy_wall = pa.link[self.dummy]
        # wall normals (into the fluid): from each wall particle's dummies towards it
        self.normal_x, self.normal_z = wall_normals(pa)
        self._pairs = NeighbourBuffers()
        self.exact_pairs = ExactPairs()  # sph.projection = "exact"'s operator's buffers
        self._paddle_at = PaddleAt()
        self.consistent = self.physics.gradient == "consistent"
        reprojection.check(self.physics)  # what the exact projection needs, if it is on
        # the consistent pressure gradient (sph.gradient_intercept)
        self._grad_p = (
            cs.fitted_gradient if self.physics.gradient_intercept == "fitted" else _own_gradient
        )
        self._rest_sum = lattice_sum(self.physics.h / self.physics.dx) if self.consistent else 1.0
        self._lattice_stiffness = lattice_stiffness(self.physics.h / self.physics.dx)
        # for sph.surface_offset = "stretched": the bed line under each x (the upward
        # walls' particles dx/2 beneath it) and the still level (the top fluid row + dx/2)
        up = w & (self.normal_z > 0.5)
        order = np.argsort(pa.x[up], kind="stable")
        self._bed_x = pa.x[up][order]
        self._bed_z = pa.z[up][order] + half * self.normal_z[up][order]
        f = self.fluid
        self._level = float(pa.z[f].max()) + half if f.any() else 0.0

    def _keep_in_box(self, dt: float) -> int:
        """The box clamp (:func:`.guards.keep_in_box`): fluid nearer than dx/4 to
        the box's sides and bed back at dx/4; returns how many it moved."""
        return guards.keep_in_box(self, dt)

    def stable_dt(self, cfl: float, viscous: float, force: float, dt_max: float) -> float:
        """Eq. 20 at the current state (see :mod:`isphflume.sph.timestep`), s."""
        pa, ph = self.particles, self.physics
        speed = max_speed(pa.u, pa.w, self.fluid)
        if self.paddle is not None:
            speed = max(speed, abs(self._paddle_at.velocity(self.paddle, self.time)))
        return time_step(
            ph.h, speed, self.accel_max, ph.nu, ph.gravity, cfl, viscous, force, dt_max
        )

    # ------------------------------------------------------------------ the step
    def step(self, dt: float) -> StepInfo:
        """Advance by dt (s) with the projection method; see the module docstring."""
        clock = _Clock()
        if self.physics.position_update == "leapfrog":
            self._drift(0.5 * dt, self.time + 0.5 * dt)  # to the midpoint, with u^n
        nb = find_neighbours(self.particles.x, self.particles.z, self.active, self.physics.h, self._pairs)  # fmt: skip
        clock.lap("neighbours")
        reg = self.classify(nb)
        us, ws, visc = self.predict(nb, reg, dt)
        clock.lap("operators")
        source, accel, offset = self.source(nb, reg, us, ws, dt)
        clock.lap("operators")
        p, pd, info = self.solve(nb, reg, source, accel, offset, dt, clock)
        gx, gz = self.pressure_gradient(nb, reg, p, pd)
        self.correct(reg, us, ws, gx, gz, p, dt)
        taken = 0  # the exact projection's GMRES iterations
        if self.physics.projection == "exact":
            hx, hz, taken = self.project_exactly(nb, reg, dt)
            gx, gz = gx + hx, gz + hz
        for _ in range(self.physics.projection_passes - 1):
            hx, hz = self.reproject(nb, reg, dt)
            gx, gz = gx + hx, gz + hz
        if self.absorber is not None:
            pa = self.particles
            self.corrections["absorber"] += self.absorber.damp(pa.x, pa.u, pa.w, self.fluid, dt)
        clock.lap("update")
        self.move(nb, reg, dt)
        # force per unit mass on the fluid (eq. 20): pressure, viscous and gravity
        f, ph = self.fluid, self.physics
        acc = np.hypot(visc[0][f] - gx[f] / ph.density, visc[1][f] - ph.gravity - gz[f] / ph.density)  # fmt: skip
        self.accel_max = float(acc.max()) if acc.size else 0.0
        self.time += dt
        self.steps += 1
        clock.lap("update")
        return StepInfo(
            dt=dt,
            ppe_iterations=info.iterations,
            ppe_residual=info.residual,
            amg_rebuilt=info.rebuilt,
            projection_iterations=taken,
            n_free_surface=int(reg.surface.sum()),
            timings=clock.stages,
        )

    # 2. classify ------------------------------------------------------------------
    def classify(self, nb) -> Regions:
        """Free surface, splashes, dry walls, normals and the near-surface band, once a
        step (:func:`.regions.classify`)."""
        return regions.classify(self, nb)

    # 3. predict ---------------------------------------------------------------------
    def predict(self, nb, reg: Regions, dt: float):
        """u* = u^n + dt (nu lap u^n + g) on fluid (eqs. 6, 18); walls take their
        prescribed velocity at t^{n+1}.  Returns u*, w* and the viscous acceleration
        (:func:`.prediction.predict`).  Keeps u^n for the walls' rows and the move."""
        pa = self.particles
        self._u_n, self._w_n = pa.u.copy(), pa.w.copy()
        return prediction.predict(self, nb, reg, dt)

    # 4. source ----------------------------------------------------------------------
    def source(self, nb, reg: Regions, us, ws, dt: float):
        """The PPE's right-hand side, the walls' (g - a_wall) and the dummies' offsets
        (:func:`.ppe_source.source`)."""
        return ppe_source.source(self, nb, reg, us, ws, dt)

    def fluid_velocity_gradient(self, nb, lfluid, u, w):
        """(du/dx, du/dz, dw/dx, dw/dz) over the fluid neighbours, 1/s
        (:func:`.prediction.fluid_velocity_gradient`)."""
        return prediction.fluid_velocity_gradient(self, nb, lfluid, u, w)

    def step_end_divergence(self, reg: Regions, dt: float):
        """The divergence s (1/s) that makes u^{n+1} divergence-free at the step's end
        (:func:`.ppe_source.step_end_divergence`)."""
        return ppe_source.step_end_divergence(self, reg, dt)

    # 5. solve -----------------------------------------------------------------------
    def solve(self, nb, reg: Regions, source, accel, offset, dt: float, clock):
        """The PPE (eq. 19, or the consistent Laplacian) as one sparse matrix, warm-started
        from the last pressure (:func:`.pressure_stage.solve`).  Returns p, the pressure
        each particle carries as a neighbour and the solve's record."""
        return pressure_stage.solve(self, nb, reg, source, accel, offset, dt, clock)

    def everywhere(self, reg: Regions, on_unknowns: np.ndarray) -> np.ndarray:
        """A pressure (Pa) over all particles from its values on the PPE's unknowns (the
        active particles): 0 on the Dirichlet rows, a dummy's its wall's."""
        take = self.taken_from(reg)
        return np.where(take >= 0, on_unknowns[take], 0.0)

    def taken_from(self, reg: Regions) -> np.ndarray:
        """particle -> the unknown whose value it takes in :meth:`everywhere`: its own
        (active), its wall's (a dummy), -1 on the Dirichlet rows (0)."""
        take = self.unknown.copy()
        take[reg.dirichlet] = -1
        take[self.dummy] = take[self.dummy_wall]
        return take

    def _wall_flow(self, nb, reg: Regions):
        """The walls' rows' velocity gradient (1/s) and wall gap (m), or (None, 0)
        (:func:`.pressure_stage.wall_flow`)."""
        return pressure_stage.wall_flow(self, nb, reg)

    def surface_offset(self):
        """How far beyond a free-surface particle p = 0 lies, m
        (:func:`.pressure_stage.surface_offset`)."""
        return pressure_stage.surface_offset(self)

    # 6. correct ---------------------------------------------------------------------
    def pressure_gradient(self, nb, reg: Regions, p, pd):
        """grad p on fluid (Pa/m): the consistent gradient over the PPE's neighbour set
        (:mod:`.sph.consistent`), or eq. 15 with its surface and depth treatments
        (:func:`isphflume.sph.eq15.eq15_gradient`).  A splash (a drop of fewer than
        SPLASH_NEIGHBOURS fluid neighbours) feels no pressure from the fluid: its
        neighbours' pressures, read across a support it mostly lacks, shot such drops out
        of the dam-break tank.  With sph.splash = "walls" it feels its walls'
        (:func:`.splashes.wall_gradient`)."""
        if self.consistent:
            gx, gz = self._grad_p(
                nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, self.vol, p, pd, self.fluid, ~reg.dry,
                *reg.lmat, self.fluid & ~reg.surface,
            )  # fmt: skip
        else:
            gx, gz = eq15_gradient(
                self.physics, nb, self.vol, self.fluid, self.particles.z, reg, p, pd
            )
        gx[reg.splash] = 0.0
        gz[reg.splash] = 0.0
        if self.physics.splash == "walls" and reg.splash.any():
            wx, wz, ok = splashes.wall_gradient(self, nb, reg, p, pd)
            gx[ok], gz[ok] = wx[ok], wz[ok]
        return gx, gz

    def correct(self, reg: Regions, us, ws, gx, gz, p, dt: float) -> None:
        """u^{n+1} = u* - dt/rho grad p (eq. 9) on fluid; walls keep their prescribed
        velocity.  Also books the work the paddle's pressure did over the step."""
        pa, ph, f = self.particles, self.physics, self.fluid
        self._book_paddle_work(p, dt)
        pa.u[f] = us[f] - dt / ph.density * gx[f]
        pa.w[f] = ws[f] - dt / ph.density * gz[f]
        pa.u[~f] = us[~f]
        pa.w[~f] = ws[~f]

    def _book_paddle_work(self, p, dt: float) -> None:
        """Add the work (J/m) the pressure p (Pa) on the paddle did over the step: its
        wall particles' pressure on a face dx long, along the normal into the fluid,
        times the paddle's velocity at the step's midpoint."""
        if self.paddle is None:
            return
        pa = self.particles
        mv = pa.moving & (pa.kind == WALL)
        force_x = float(np.sum(p[mv] * self.normal_x[mv])) * self.physics.dx
        self.paddle_work += (
            force_x * self._paddle_at.velocity(self.paddle, self.time + 0.5 * dt) * dt
        )

    # 6b. reproject ------------------------------------------------------------------
    def reproject(self, nb, reg: Regions, dt: float):
        """A further pass of the projection (sph.projection_passes > 1): one V-cycle of the
        step's matrix (:func:`.reprojection.reproject`).  Returns grad phi (Pa/m)."""
        return reprojection.reproject(self, nb, reg, dt)

    def project_exactly(self, nb, reg: Regions, dt: float):
        """The exact projection (sph.projection = "exact"): GMRES on (dt/rho) div(grad phi)
        = div u^{n+1} - s (:func:`.reprojection.exact_projection`).  Returns grad phi (Pa/m)
        and the iterations taken (sph.projection_stop: fewer where it stops at tolerance)."""
        return reprojection.exact_projection(self, nb, reg, dt, self.physics.projection_iterations)

    # 7. move ------------------------------------------------------------------------
    def move(self, nb, reg: Regions, dt: float) -> None:
        """r^{n+1} from u^{n+1} (the leapfrog by default), the Fickian shift, the paddle's
        prescribed position and the wall guard when on, all counted (:func:`.motion.move`)."""
        motion.move(self, nb, reg, dt)

    def _drift(self, dt: float, t: float) -> None:
        """The fluid by dt u, the paddle to its position at t (:func:`.motion.drift`)."""
        motion.drift(self, dt, t)

    def shift(self, nb, reg: Regions, dt: float):
        """The Fickian shift (Lind et al. 2012) over a step of dt (s), m
        (:func:`.shifting.shift`)."""
        return shifting.shift(self, nb, reg, dt)

    def _by_walls(self, reg: Regions | None):
        """The fluid with a wall particle among its neighbours, or all the fluid
        (:func:`.shifting.by_walls`)."""
        return shifting.by_walls(self, reg)

    def _off_walls(self, nb, sx, sz, reg: Regions | None = None, coeff=None):
        """The shift less its part towards a wall particle it would carry nearer than
        SHIFT_WALL_GAP dx, and the hold of those nearer (:func:`.shifting.off_walls`)."""
        return shifting.off_walls(self, nb, sx, sz, reg, coeff)


def _own_gradient(*args):
    """cs.corrected_gradient with fitted_gradient's arguments (the ``fit`` mask unused)."""
    return cs.corrected_gradient(*args[:-1])


class _Clock:
    """Wall seconds per stage of a step (StepInfo.timings)."""

    def __init__(self) -> None:
        self.stages: dict[str, float] = {}
        self._last = _time.perf_counter()

    def lap(self, stage: str) -> None:
        now = _time.perf_counter()
        self.stages[stage] = self.stages.get(stage, 0.0) + now - self._last
        self._last = now


__all__ = ["Flume", "Physics", "Regions", "StepInfo", "Paddle", "FLUID", "WALL", "DUMMY"]
# the stages' thresholds, importable from here as before (each lives with its stage's code)
__all__ += ["SPLASH_NEIGHBOURS", "WET_BELOW", "EXTRAPOLATION_MIN", "FLUID_DET_MIN"]
__all__ += ["SHIFT_BAND_DIV_R", "SHIFT_CAP", "SHIFT_WALL_GAP", "SHIFT_COUNTED"]
