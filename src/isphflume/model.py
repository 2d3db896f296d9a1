"""The flume: particles + paddle + settings, and the projection step that advances them.

``Flume.step(dt)`` is the ISPH projection method of the paper (section 2, eqs. 6-10),
in this order:

1. neighbours   cell-linked search on r^n (cells of side 2h), pair kernel data
2. surface      div r + cone scan (+ div r < 1.5 directly) on fluid (sph.freesurface);
                its outward normal n; p = 0 on the surface, dx/2 beyond a surface
                particle along n, which makes that particle's p an unknown extrapolated
                from the fluid below (or, with sph.free_surface_pressure = "particle", the
                paper's p = 0 on the particle); splashes and dry walls -> p = 0
3. predict      u* = u^n + dt (nu lap u^n + g) on fluid (eqs. 6, 18); walls take their
                prescribed velocity at t^{n+1}, dummies their wall's
4. source       div u* (eq. 16) over fluid neighbours -> rho/dt div u* (eq. 8), plus a
                density-invariant relaxation term when on
5. PPE          one sparse matrix (eq. 19), Krylov solve, warm-started from p^n
6. correct      u^{n+1} = u* - dt/rho grad p^{n+1} (eqs. 9, 15), each particle's sum
                measured from its surface's pressure, and its own-pressure term (the
                repulsion) capped at sph.repulsion_cap rho g dx; away from the surface the
                hydrostatic part of p with its exact gradient; on free-surface particles
                the normal part of grad p doubled (the mirrored half support); with
                sph.rim_pressure = "neighbours", interior particles with a truncated
                support leave their own p out of eq. 15; splashes (drops of < 6 fluid
                neighbours) feel no pressure
7. move         r^{n+1} = r^n + dt (u^n + u^{n+1})/2  (or eq. 10: dt u^{n+1}), plus the
                Fickian shift (Lind et al. 2012) beyond a support from the surface
                when on; the paddle moves to its
                prescribed position at t^{n+1}; a safeguard keeps fluid off the walls

Wall particles are unknowns of the same PPE, with Neumann rows (see sph.ppe) instead of
eq. 19: dp/dn = rho (g - a_wall) . n + rho/dt (u - u_wall) . n.

A step is a plain method over flat arrays: a test can build a Flume from ten particles.
Units: SI (m, s, kg, Pa).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from .particles import DUMMY, FLUID, WALL, Particles
from .sph import consistent as cs
from .sph import operators as op
from .sph.freesurface import free_surface
from .sph.kernel import alpha_d, lattice_sum
from .sph.neighbours import NeighbourBuffers, find_neighbours
from .sph.ppe import PressureSolver, assemble
from .sph.timestep import max_speed, time_step


class Paddle(Protocol):
    """A prescribed rigid horizontal motion: displacement (m) and velocity (m/s) at t (s)."""

    def position_at(self, t: float) -> float: ...

    def velocity_at(self, t: float) -> float: ...


@dataclass(frozen=True)
class Physics:
    """The numbers a step needs (taken from a :class:`~isphflume.config.Case`)."""

    dx: float
    h: float
    density: float = 1000.0
    viscosity: float = 1.0e-6  # the fluid's, m^2/s
    particle_viscosity: float = 0.003  # C of nu_p = C h sqrt(g h), see nu
    gravity: float = 9.81
    free_surface_threshold: float = 1.75
    free_surface_scan: bool = True
    gradient: str = "symmetric"
    dummy_pressure: str = "hydrostatic"
    wall_slip: str = "no-slip"
    density_correction: float = 0.5
    shifting: float = 0.5
    position_update: str = "trapezoid"
    surface_pressure_gradient: str = "mirrored"
    free_surface_pressure: str = "extrapolated"
    rim_pressure: str = "own"
    free_surface_direct: float = 1.5
    hydrostatic_correction: bool = True
    repulsion_cap: float = 2.0
    surface_shift: bool = False

    @property
    def nu(self) -> float:
        """The viscosity of eq. 18, m^2/s: the fluid's plus a particle-scale one,
        C h sqrt(g h), which vanishes as h^1.5 with refinement (sph.particle_viscosity)."""
        return self.viscosity + self.particle_viscosity * self.h * np.sqrt(self.gravity * self.h)

    @property
    def eta2(self) -> float:
        """eta^2 = 0.01 h^2 of eqs. 18-19, m^2."""
        return 0.01 * self.h * self.h

    @classmethod
    def from_case(cls, case) -> Physics:
        s = case.sph
        return cls(
            dx=case.resolution.dx,
            h=case.h,
            density=case.fluid.density,
            viscosity=case.fluid.viscosity,
            particle_viscosity=s.particle_viscosity,
            gravity=case.fluid.gravity,
            free_surface_threshold=s.free_surface_threshold,
            free_surface_scan=s.free_surface_scan,
            gradient=s.gradient,
            dummy_pressure=s.dummy_pressure,
            wall_slip=s.wall_slip,
            density_correction=s.density_correction,
            shifting=s.shifting,
            position_update=s.position_update,
            surface_pressure_gradient=s.surface_pressure_gradient,
            free_surface_pressure=s.free_surface_pressure,
            rim_pressure=s.rim_pressure,
            free_surface_direct=min(s.free_surface_direct, s.free_surface_threshold),
            hydrostatic_correction=s.hydrostatic_correction,
            repulsion_cap=s.repulsion_cap,
        )


@dataclass
class StepInfo:
    """What one step did: its dt (s), the PPE solve, the free surface, stage timings (s)."""

    dt: float
    ppe_iterations: int
    ppe_residual: float
    amg_rebuilt: bool
    n_free_surface: int
    timings: dict[str, float]


@dataclass
class Flume:
    """Particles, an optional paddle and the physics; ``step`` advances them by dt."""

    particles: Particles
    physics: Physics
    solver: PressureSolver = field(default_factory=PressureSolver)
    paddle: Paddle | None = None
    time: float = 0.0
    steps: int = 0
    accel_max: float = 0.0  # largest fluid acceleration of the last step, m/s^2
    wall_corrections: int = 0  # particles the wall safeguards put back in the last step
    wall_corrections_total: int = 0  # ... and over the run

    def __post_init__(self) -> None:
        pa = self.particles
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
        d = self.dummy
        nx = np.zeros(pa.n)
        nz = np.zeros(pa.n)
        np.add.at(nx, pa.link[d], pa.x[pa.link[d]] - pa.x[d])
        np.add.at(nz, pa.link[d], pa.z[pa.link[d]] - pa.z[d])
        norm = np.hypot(nx, nz)
        norm[norm == 0] = 1.0
        self.normal_x, self.normal_z = nx / norm, nz / norm
        self._pairs = NeighbourBuffers()

    def _keep_in_box(self, dt: float) -> int:
        """Put fluid particles nearer than dx/4 to the box's left (the paddle's face, when
        there is a paddle), right or bottom side back at dx/4, without velocity into it."""
        pa, f = self.particles, self.fluid
        x_lo, x_hi, z_lo = self.box
        v_lo = 0.0
        if self.paddle is not None:
            x_lo += self.paddle.position_at(self.time + dt)
            v_lo = self.paddle.velocity_at(self.time + dt)
        gap = 0.25 * self.physics.dx
        left = f & (pa.x < x_lo + gap)
        right = f & (pa.x > x_hi - gap)
        bed = f & (pa.z < z_lo + gap)
        pa.x[left] = x_lo + gap
        pa.u[left] = np.maximum(pa.u[left], v_lo)
        pa.x[right] = x_hi - gap
        pa.u[right] = np.minimum(pa.u[right], 0.0)
        pa.z[bed] = z_lo + gap
        pa.w[bed] = np.maximum(pa.w[bed], 0.0)
        return int(left.sum() + right.sum() + bed.sum())

    # ------------------------------------------------------------------ time step
    def stable_dt(self, cfl: float, viscous: float, force: float, dt_max: float) -> float:
        """Eq. 20 at the current state (see :mod:`isphflume.sph.timestep`), s."""
        pa, ph = self.particles, self.physics
        speed = max_speed(pa.u, pa.w, self.fluid)
        if self.paddle is not None:
            speed = max(speed, abs(self.paddle.velocity_at(self.time)))
        return time_step(
            ph.h, speed, self.accel_max, ph.nu, ph.gravity, cfl, viscous, force, dt_max
        )

    # ------------------------------------------------------------------ the step
    def step(self, dt: float) -> StepInfo:
        """Advance by dt (s) with the projection method; see the module docstring."""
        pa, ph = self.particles, self.physics
        rho = ph.density
        t = {}
        clock = _time.perf_counter()

        def lap(stage: str) -> None:
            nonlocal clock
            now = _time.perf_counter()
            t[stage] = t.get(stage, 0.0) + now - clock
            clock = now

        # 1. neighbours
        nb = find_neighbours(pa.x, pa.z, self.active, ph.h, self._pairs)
        lap("neighbours")

        # 2. free surface: fluid by div r (sph.freesurface); a wall particle with no fluid
        #    level with or above it is dry and gets p = 0 too
        pa.div_r = op.divergence_of_position(
            nb.ptr, nb.xij, nb.zij, nb.fij, self.vol, self.active, nb.idx
        )
        grad_c = op.concentration_gradient(
            nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, self.vol, self.fluid
        )  # used by the surface scan and by shifting
        surface = free_surface(
            pa.div_r, self.fluid, ph.free_surface_threshold, nb, self.vol,
            ph.free_surface_scan, grad_c, ph.free_surface_direct,
        )  # fmt: skip
        # a splash: a fluid particle with few fluid neighbours carries no pressure
        splash = self.fluid & (op.fluid_neighbour_count(nb.ptr, nb.idx, self.fluid) < 6)
        surface |= splash
        wet = op.wet_walls(nb.ptr, nb.idx, nb.zij, pa.kind, WALL, FLUID, 0.5 * ph.dx)
        surface |= (pa.kind == WALL) & ~wet
        pa.free_surface = surface
        top = self.fluid & surface
        # the surface's outward normal n = -grad C/|grad C| on free-surface fluid, from the
        # fluid and the wet boundary only: a dry wall above the water line (and its
        # dummies) would tilt n away from the wall at a corner
        dry = (pa.kind == WALL) & ~wet
        dry[self.dummy] = dry[self.dummy_wall]
        gcx, gcz = op.concentration_gradient_over(
            nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, self.vol, top, ~dry
        )
        gnorm = np.hypot(gcx, gcz)
        has_normal = top & (gnorm > 0.0)
        safe = np.where(has_normal, gnorm, 1.0)
        n_x = np.where(has_normal, -gcx / safe, 0.0)
        n_z = np.where(has_normal, -gcz / safe, 0.0)
        dirichlet = surface  # rows with a known pressure: 0
        depth = None
        if ph.free_surface_pressure == "extrapolated":
            # p = 0 on the surface itself, dx/2 beyond a surface particle's centre along n,
            # not on the centre (the paper's, which puts every pressure rho g dx/2 low):
            # the particle's p is an unknown of the PPE, extrapolated linearly from the
            # interior fluid below it to 0 on the surface (sph.ppe). A splash, or a surface
            # particle with no interior fluid below it, keeps p = 0
            held = top & ~splash
            ell = op.surface_depth(
                nb.ptr, nb.idx, nb.wij, pa.x, pa.z, n_x, n_z, self.fluid & ~surface, held
            )
            extrapolated = held & (ell > 0.25 * ph.dx)
            depth = np.where(extrapolated, ell, 0.0)
            dirichlet = surface & ~extrapolated

        consistent = ph.gradient == "consistent"
        include = lmat = q = None
        if consistent:
            # one neighbour set for the gradient and the Laplacian: fluid, wet walls and
            # their dummies (a dry wall's p = 0 is no extrapolation of the fluid's)
            include = ~dry
            lmat = cs.correction_matrix(
                nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, self.vol, self.fluid, include, cs.DET_MIN
            )
            q = cs.laplacian_correction(
                nb.ptr, nb.idx, nb.xij, nb.zij, nb.rij2, nb.fij, self.vol, ph.eta2, self.fluid,
                include, *lmat,
            )  # fmt: skip

        # 3. predictor (eq. 6): viscous (eq. 18) and gravity on fluid; walls prescribed
        u_n, w_n = pa.u.copy(), pa.w.copy()
        ax, az = op.viscous_acceleration(
            nb.ptr, nb.idx, nb.xij, nb.zij, nb.rij2, nb.fij, self.vol, pa.u, pa.w, pa.link,
            ph.nu, ph.eta2, self.fluid, self.skip_viscous,
        )  # fmt: skip
        us = pa.u + dt * ax
        ws = pa.w + dt * (az - ph.gravity)
        wall = pa.kind != FLUID
        if self.paddle is not None:
            v_wall = self.paddle.velocity_at(self.time + dt)
            us[pa.moving] = v_wall
        us[wall & ~pa.moving] = 0.0
        ws[wall] = 0.0
        lap("operators")

        # 4. source (eqs. 8, 16)
        div_us = op.projection_source(
            nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, self.vol, us, ws, self.fluid
        )
        source = -(rho / dt) * div_us  # the matrix is minus the Laplacian
        if ph.density_correction > 0:
            # density-invariant term after Asai et al. (2012), lap p += gamma (rho0 - rho*)/dt^2
            # with rho* = rho sum_j V_j W_ij; written as relaxation over tau = sqrt(h/g), i.e.
            # gamma = density_correction * dt / tau, so its strength per unit time does not
            # depend on dt (Asai's form grows as 1/dt^2 when a step is shortened)
            csum = op.kernel_sum(nb.ptr, nb.idx, nb.wij, self.vol, self.active, alpha_d(ph.h))
            tau = np.sqrt(ph.h / max(ph.gravity, 1e-12))
            rest = lattice_sum(ph.h / ph.dx) if consistent else 1.0
            relax = ph.density_correction * rho * (rest - csum) / (dt * tau)
            if consistent:
                # the kernel sum measures density only on a full support: not on the
                # surface nor within a support of it, where it is low for want of air
                full = self.fluid & ~surface
                full &= op.fluid_neighbour_count(nb.ptr, nb.idx, surface) == 0
                relax = np.where(full, relax, 0.0)
            source -= relax
        # wall rows are Neumann rows: dp/dn from (g - a_wall), a_wall the paddle's
        accel_x = np.zeros(pa.n)
        accel_z = np.full(pa.n, -ph.gravity)
        if self.paddle is not None:
            a_wall = (
                self.paddle.velocity_at(self.time + dt) - self.paddle.velocity_at(self.time)
            ) / dt
            accel_x[pa.moving] = -a_wall
        offset = np.zeros(pa.n)
        if ph.dummy_pressure == "hydrostatic":
            # p_dummy = p_wall + rho (g - a_wall) . (r_dummy - r_wall)
            d, w_ = self.dummy, self.dummy_wall
            offset[d] = rho * (
                accel_x[d] * (pa.x[d] - pa.x[w_]) + accel_z[d] * (pa.z[d] - pa.z[w_])
            )
        lap("operators")

        # 5. PPE (eq. 19), warm-started from the last pressure
        a, rhs = assemble(
            nb, self.vol, pa.link, pa.kind, self.unknown, dirichlet, ph.eta2, source, offset,
            (accel_x, accel_z), rho, ph.h, (u_n, w_n), (self.normal_x, self.normal_z), dt,
            depth, 0.5 * ph.dx, include, q,
        )  # fmt: skip
        lap("ppe_assembly")
        p_act, info = self.solver.solve(a, rhs, pa.p[self.active])
        lap("ppe_solve")
        p = np.zeros(pa.n)
        p[self.active] = p_act
        p[dirichlet] = 0.0
        p[self.dummy] = p[self.dummy_wall]
        pa.p = p
        pd = p + offset  # what each particle's pressure is as a neighbour
        # eq. 15's sum of p_i + p_j is not blind to a constant: it is the difference form
        # plus 2 p_i grad C_i, a repulsion in proportion to p_i. Each particle measures its
        # sum from a reference p_ref:
        # - near the surface, the surface's own pressure (the Shepard average over its
        #   surface neighbours), so that moving p = 0 from the surface particles to the
        #   surface moves where p is zero, not the force (measured without it: the second
        #   row rose at 1.0 m/s^2 in a still tank's first step);
        # - at depth, no more than repulsion_cap rho g dx below p_i: the full repulsion of
        #   a deep particle's hydrostatic pressure is what made the square lattice shear
        #   along its diagonals out of a still tank's bottom corners (0.10 m/s after 1 s
        #   at dx = 0.01; 0.019 with the cap at 2 rho g dx, a background pressure of two
        #   rows of water, which still keeps particles from clumping: at 1, 0.15 m/s)
        p_ref = np.zeros(pa.n)
        if ph.free_surface_pressure == "extrapolated":
            p_ref, _, near = op.shepard_average(nb.ptr, nb.idx, nb.wij, p, p, top, self.fluid)
            p_ref[~near] = 0.0
        floor_ref = p_ref.copy()  # a wall counts as at least its surface's pressure
        if ph.repulsion_cap > 0:
            cap = ph.repulsion_cap * rho * ph.gravity * ph.dx
            p_ref = np.where(self.fluid, np.maximum(p_ref, p - cap), p_ref)
        wall_floor = ~self.fluid  # a wall cannot pull: the Neumann extrapolation above
        # the water line gives negative wall pressures that would suck fluid into the wall

        # 6. corrector (eqs. 9, 15)
        def gradient(symmetric: bool, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return op.pressure_gradient_gauged(
                nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, self.vol, p, pd, symmetric, mask,
                p_ref, wall_floor, floor_ref,
            )  # fmt: skip

        def difference_form_on(mask, gx, gz):
            hx, hz = gradient(False, mask)
            return np.where(mask, hx, gx), np.where(mask, hz, gz)

        if consistent:
            gx, gz = cs.corrected_gradient(
                nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, self.vol, p, pd, self.fluid, include,
                *lmat,
            )  # fmt: skip
        else:
            gx, gz = gradient(ph.gradient not in ("difference", "corrected"), self.fluid)
        if consistent:
            pass
        elif ph.rim_pressure == "neighbours" and ph.gradient == "symmetric":
            # a particle the cone scan keeps interior although its support is truncated
            # (div r below the free-surface threshold) leaves its own pressure out of
            # eq. 15: sum_j V_j p_j grad W_ij, the symmetric and difference forms averaged.
            # Eq. 15's own term, 2 p_i grad C_i, has no counterpart in the PPE's stencil,
            # and made such a particle's pressure flip sign and grow 1.5 times a step (a
            # wet-bed dam break at dx = 0.01 blew up so at t = 0.17 s)
            rim = self.fluid & ~surface & (pa.div_r < ph.free_surface_threshold)
            hx, hz = gradient(False, rim)
            gx = np.where(rim, 0.5 * (gx + hx), gx)
            gz = np.where(rim, 0.5 * (gz + hz), gz)
        if ph.gradient in ("corrected", "hybrid"):
            # hybrid: the renormalised form on the surface layer and the one below it (whose
            # supports the surface truncates), eq. 15 in the bulk
            band = surface | (self.fluid & (pa.div_r < 1.95))
            mask = self.fluid if ph.gradient == "corrected" else band
            lxx, lxz, lzx, lzz = op.gradient_correction(
                nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, self.vol, mask
            )
            if ph.gradient == "hybrid":
                # eq. 15 inside; at the free surface, where eq. 15 sees half a support and
                # lets the surface layer fall at ~g/2, the renormalised difference form
                gx, gz = difference_form_on(band, gx, gz)
            gx, gz = lxx * gx + lxz * gz, lzx * gx + lzz * gz
        if (
            not consistent
            and ph.surface_pressure_gradient == "mirrored"
            and ph.gradient
            in (
                "symmetric",
                "difference",
            )
        ):
            # a free-surface particle sees half a kernel support: eq. 15 there gives about
            # half the normal pressure gradient that holds it up (still water's top row
            # falls at ~g/2).  The missing half, mirrored through the surface with p
            # antisymmetric (p = 0 on it), gives as much again in the normal direction
            # n = -grad C/|grad C|: double the normal part.  (The image's tangential part
            # would cancel the particle's own; we keep that, as it carries the particle's
            # response to its neighbours.)  The renormalised gradients ("corrected",
            # "hybrid") make up for the half support already, so they are left alone.
            if ph.free_surface_pressure != "particle":
                # p_i is not 0 there: the difference form, which no constant shifts
                gx, gz = difference_form_on(top, gx, gz)
            g_n = gx * n_x + gz * n_z
            gx = gx + g_n * n_x
            gz = gz + g_n * n_z
        if not consistent and ph.surface_pressure_gradient == "interpolated":
            # a free-surface particle sees half a kernel support: eq. 15 there gives about
            # half the pressure gradient that holds it up (still water's top row falls at
            # ~g/2); it takes instead the Shepard average of grad p on the fluid below it
            # (its own where it has no such neighbour)
            sx, sz, ok = op.shepard_average(
                nb.ptr, nb.idx, nb.wij, gx, gz, self.fluid & ~surface, self.fluid & surface
            )
            gx = np.where(ok, sx, gx)
            gz = np.where(ok, sz, gz)
        if ph.hydrostatic_correction and ph.gradient in ("symmetric", "difference"):
            # p's hydrostatic part, rho g (z0 - z), with its exact gradient -rho g e_z: on
            # a distorted support eq. 15 makes of that linear field rho g M e_z instead
            # (M = sum_j V_j r_ij (x) grad W_ij: -I on a regular one, 1 % off for
            # h = 1.3 dx; tilted by a sheared lattice), a force in proportion to the
            # depth. Replaced on "deep" fluid: not a surface particle, and none among its
            # neighbours (a truncated support is the surface treatment's: there the same
            # replacement made a still tank move at 0.03 m/s within 0.12 s). With it, a
            # still tank's pressure is within 0.06 % at dx = 0.01. The renormalised
            # gradients ("corrected", "hybrid") are left alone.
            deep = self.fluid & ~surface
            deep &= op.fluid_neighbour_count(nb.ptr, nb.idx, surface) == 0
            # eq. 15's difference form of z is -M e_z, so that of rho g (z0 - z) is rho g M
            zx, zz = op.gradient_difference(
                nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, self.vol, pa.z, deep
            )
            gx = np.where(deep, gx + rho * ph.gravity * zx, gx)
            gz = np.where(deep, gz - rho * ph.gravity * (1.0 - zz), gz)
        # a splash, a particle with fewer than 6 fluid neighbours, is a drop in air: no
        # pressure acts on it (its p = 0 on every side); its neighbours' pressures, read
        # across a support it mostly lacks, shot such drops out of the dam-break tank
        # (3 runs in 7 at dx = 0.04 when the jet hit the far wall; 1 in 7 without them)
        gx[splash] = 0.0
        gz[splash] = 0.0
        f = self.fluid
        pa.u[f] = us[f] - dt / rho * gx[f]
        pa.w[f] = ws[f] - dt / rho * gz[f]
        pa.u[wall] = us[wall]
        pa.w[wall] = ws[wall]
        lap("update")

        # 7. move
        if ph.position_update == "trapezoid":
            pa.x[f] += 0.5 * dt * (u_n[f] + pa.u[f])
            pa.z[f] += 0.5 * dt * (w_n[f] + pa.w[f])
        else:  # eq. 10
            pa.x[f] += dt * pa.u[f]
            pa.z[f] += dt * pa.w[f]
        if ph.shifting > 0:
            # no shift within a kernel support of the free surface: there grad C is the
            # surface's, not disorder's, and would push particles into the surface layer
            near_surface = op.fluid_neighbour_count(nb.ptr, nb.idx, surface & self.fluid) > 0
            shift_band = surface | (pa.div_r < 1.7) | near_surface
            sx, sz = op.shifting_displacement(
                grad_c[0], grad_c[1], self.fluid, shift_band,
                ph.shifting * ph.h**2, 0.1 * ph.dx,
            )  # fmt: skip
            if consistent and ph.surface_shift:
                # the band: the part of the shift tangential to the surface (Lind et al.
                # 2012), the normal smoothed over the surface particles of the support
                band = self.fluid & shift_band
                mx, mz, ok = op.shepard_average(nb.ptr, nb.idx, nb.wij, n_x, n_z, has_normal, band)
                mx = np.where(has_normal, mx + n_x, mx)
                mz = np.where(has_normal, mz + n_z, mz)
                mn = np.hypot(mx, mz)
                ok = band & (mn > 0)
                mn = np.where(ok, mn, 1.0)
                mx, mz = mx / mn, mz / mn
                dcn = grad_c[0] * mx + grad_c[1] * mz
                tx = -ph.shifting * ph.h**2 * (grad_c[0] - dcn * mx)
                tz = -ph.shifting * ph.h**2 * (grad_c[1] - dcn * mz)
                tm = np.hypot(tx, tz)
                cap = 0.1 * ph.dx
                scale = np.where(tm > cap, cap / np.maximum(tm, 1e-300), 1.0)
                sx = np.where(ok, tx * scale, sx)
                sz = np.where(ok, tz * scale, sz)
            # carry the velocity with the shift: u(r + dr) = u + dr . grad u
            gux, guz, gwx, gwz = op.velocity_gradient(
                nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, self.vol, pa.u, pa.w, self.fluid
            )
            pa.u[f] += sx[f] * gux[f] + sz[f] * guz[f]
            pa.w[f] += sx[f] * gwx[f] + sz[f] * gwz[f]
            pa.x[f] += sx[f]
            pa.z[f] += sz[f]
        if self.paddle is not None and pa.moving.any():
            pa.x[pa.moving] = self._x0_moving + self.paddle.position_at(self.time + dt)
        # safeguard: no fluid particle closer than dx/2 to a wall line (count kept)
        self.wall_corrections = op.keep_off_walls(
            nb.ptr, nb.idx, pa.x, pa.z, pa.u, pa.w, self.normal_x, self.normal_z, pa.kind,
            WALL, self.fluid, 0.5 * ph.dx,
        )  # fmt: skip
        # last resort: no fluid particle within dx/4 of the box's sides and bed (measured:
        # at eps = 0.4 a corner particle slipped under the paddle, between its lowest
        # particle and the bed, at t = 1.41 s); the count joins wall_corrections
        self.wall_corrections += self._keep_in_box(dt)
        self.wall_corrections_total += self.wall_corrections
        # force per unit mass on the fluid (eq. 20): pressure, viscous and gravity
        acc = np.hypot(ax[f] - gx[f] / rho, az[f] - ph.gravity - gz[f] / rho)
        self.accel_max = float(acc.max()) if acc.size else 0.0
        self.time += dt
        self.steps += 1
        lap("update")
        return StepInfo(
            dt=dt,
            ppe_iterations=info.iterations,
            ppe_residual=info.residual,
            amg_rebuilt=info.rebuilt,
            n_free_surface=int(surface.sum()),
            timings=t,
        )


__all__ = ["Flume", "Physics", "StepInfo", "Paddle", "FLUID", "WALL", "DUMMY"]
