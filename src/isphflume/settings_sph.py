"""The case file's ``[sph]`` section: the SPH scheme (every key, its meaning, range and
default), the presets that ``sph.scheme`` fills in for the keys a case leaves out
(:data:`SCHEMES`), the consistent scheme's measured defaults (:data:`DENSITY_CORRECTION`,
:data:`PARTICLE_VISCOSITY`, :data:`SHIFTING_A`) and what the exact projection needs
(:func:`exact_projection_lacks`).  The keys of the other sections that a scheme fills in
are :data:`isphflume.settings.SCHEME_SECTIONS`; :mod:`.config` assembles the sections
into a :class:`~isphflume.config.Case`.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field, model_validator

from .settings import Section

__all__ = [
    "SPH",
    "SCHEMES",
    "SHIFTING_A",
    "PARTICLE_VISCOSITY",
    "DENSITY_CORRECTION",
]

#: the consistent scheme's density-invariant term: off (see the README, "The consistent
#: step", for the measurements that decided it)
DENSITY_CORRECTION = 0.0
#: the consistent scheme's particle-scale viscosity C (nu_p = C h sqrt(g h), between fluid
#: particles, through the consistent Laplacian).  Fixed by a criterion set before the wave
#: was measured: the smallest of 0.005, 0.01, 0.02 for which a still tank whose surface
#: rows start displaced at random by up to 0.1 dx comes back towards rest (its largest
#: speed falling from one second to the next) at dx = 0.02 and 0.008 m.  0.01 blew up at
#: 4.5 s at dx = 0.008 (0 at 2.9 s); 0.02 fell from 0.028 to 0.012 m/s in 5 s.  See
#: tests/test_disordered_surface.py and the README
PARTICLE_VISCOSITY = 0.02

#: the shifting coefficient A of each sph.shifting_form when a case leaves it out: the
#: published ones, Skillen et al.'s (2013) 2 (their range 1-6; DualSPHysics's default) for
#: D = A h |u| dt, and 0.5 for Lind et al.'s (2012) D = A h^2 (this code's since its first
#: stop)
SHIFTING_A = {"speed": 2.0, "step": 0.5}

#: what sph.scheme fills in for the keys a case leaves out (the consistent scheme's
#: values are the fields' defaults)
SCHEMES: dict[str, dict[str, Any]] = {
    "consistent": {},
    # the paper's formulation: eq. 15, p = 0 at the free-surface particles, the plain
    # kernel gradient on them, dummies copying their wall, eq. 10's position update
    "paper": {
        "splash": "free",
        "gradient": "symmetric",
        "free_surface_pressure": "particle",
        "surface_pressure_gradient": "kernel",
        "hydrostatic_correction": False,
        "repulsion_cap": 0.0,
        "particle_viscosity": 0.0,
        "density_correction": 0.0,
        "shifting": 0.0,
        "surface_shift": False,
        "dummy_pressure": "copy",
        "position_update": "euler",
        "surface_offset": "half",
        "divergence": "difference",
        "wall_flow": "neighbour",
        "divergence_free_at": "solve",
        "free_surface_walls": "all",
        "projection": "approximate",
    },
    # eq. 15 with the treatments of the last stops (surface reference, capped repulsion,
    # mirrored surface gradient, hydrostatic correction, particle-scale viscosity)
    "eq15": {
        "splash": "free",
        "gradient": "symmetric",
        "surface_pressure_gradient": "mirrored",
        "hydrostatic_correction": True,
        "repulsion_cap": 2.0,
        "particle_viscosity": 0.003,
        "particle_viscosity_walls": True,
        "density_correction": 0.5,
        "surface_shift": False,
        "position_update": "trapezoid",
        "surface_offset": "half",
        "divergence": "difference",
        "wall_flow": "neighbour",
        "divergence_free_at": "solve",
        "free_surface_walls": "all",
        "projection": "approximate",
    },
}


class SPH(Section):
    scheme: Literal["consistent", "paper", "eq15"] = Field(
        "consistent",
        description="a preset of the keys below that the case leaves out: consistent (the"
        " consistent operator pair, sph.consistent), paper (Farhadi 2016 as printed) or eq15"
        " (eq. 15 with the last stops' treatments); paper and eq15 also fill in"
        " time.force = 0.1, solver.first_guess = last and solver.amg_rebuild_iterations ="
        " 12 (settings.SCHEME_SECTIONS)",
    )
    free_surface_threshold: float = Field(
        1.75, gt=0, lt=2, description="div r below this marks a free-surface candidate (2-D)"
    )
    free_surface_scan: bool = Field(
        True, description="keep only candidates whose outward cone holds no fluid particle"
    )
    free_surface_direct: float = Field(
        1.5,
        ge=0,
        lt=2,
        description="div r below this is free surface whatever the scan says (0: off; at"
        " most free_surface_threshold, which caps it)",
    )
    free_surface_walls: Literal["wet", "all"] = Field(
        "wet",
        description="which walls fill a support in div r and grad C of the free-surface"
        " test: the wet ones (wet: a dry wall, above the water, is the air's side) or all"
        " (the last stops': where the surface meets a wall, the dry wall above lifted the"
        " corner particle's div r over the threshold as the water there was squeezed, and"
        " the particle, then interior with air above it, was pushed into the water by its"
        " own pressure, faster each step)",
    )
    gradient: Literal["consistent", "symmetric", "difference"] = Field(
        "consistent",
        description="pressure gradient and Laplacian: the consistent pair (kernel-gradient"
        " corrected gradient, Laplacian exact for linear fields, over fluid and wet walls),"
        " or eq. 19 with eq. 15 (symmetric) or its difference form sum V_b p_ba grad W",
    )
    dummy_pressure: Literal["copy", "hydrostatic"] = Field(
        "hydrostatic", description="dummy pressure = its wall's (paper) or + rho g dz below it"
    )
    wall_slip: Literal["no-slip", "free-slip"] = "no-slip"
    density_correction: float = Field(
        DENSITY_CORRECTION,
        ge=0,
        le=10,
        description="density-invariant term: fraction of the density error removed per"
        " sqrt(h/g) (0: off)",
    )
    shifting: float = Field(
        SHIFTING_A["step"],
        ge=0,
        le=10,
        description="Fickian shifting coefficient A of dr = -D grad C (D from"
        " sph.shifting_form; a case that leaves it out gets 0.5 with step, Lind et al."
        " 2012, and 2 with speed, Skillen et al. 2013), applied beyond one kernel support"
        " from the free surface and along it within; 0: off",
    )
    shifting_form: Literal["step", "speed"] = Field(
        "step",
        description="the shift's D: A h^2 a step (step, Lind et al. 2012: the shift over a"
        " unit of time grows as 1/dt) or A h |u| dt (speed, Skillen et al. 2013: independent"
        " of the time step, none at rest). Measured on the paper's case (README, 'The"
        " shift's coefficient'): speed cuts the wave's dependence on dt by two fifths but takes 27 %"
        " more PPE iterations and ten times the box clamps (the contact line at the"
        " paddle, which the step form's shift holds off it), so step stays the default",
    )
    divergence: Literal["difference", "corrected"] = Field(
        "corrected",
        description="the PPE source's div u* over the fluid neighbours, with the consistent"
        " gradient: tr(L grad u*), kernel-gradient corrected with L from the fluid alone"
        " (corrected: exact for a linear u* on any support, so the bed's first rows read"
        " dw/dz in full), or the difference form sum V_j (u_j - u_i) . grad W_ij (eq. 16;"
        " it under-reads dw/dz where the bed truncates the support, and a solitary wave"
        " grows: see the README)",
    )
    surface_offset: Literal["half", "stretched"] = Field(
        "stretched",
        description="with free_surface_pressure = extrapolated, where p = 0 lies beyond a"
        " free-surface particle: half its layer as its column stretches, z dx / (2 d0 -"
        " dx) with z its height above the bed and d0 the still-water depth there"
        " (stretched; dx/2 at rest; it assumes water that was still at the start, as in a"
        " flume or a tank, not a dam break's column), or dx/2 (half, the last stops')",
    )
    surface_shift: bool = Field(
        True,
        description="with the consistent gradient: within a support of the free surface,"
        " the part of the shift along the surface (Lind et al. 2012); false: no shift there",
    )
    splash: Literal["walls", "free"] = Field(
        "walls",
        description="a splash (a fluid particle with fewer than 6 fluid neighbours, wet walls"
        " counted with sph.shoreline; its pressure gradient over them is left out): walls,"
        " it feels the pressure of its wet wall and dummy neighbours (the consistent gradient over them, its own p = 0) and"
        " is not shifted, so that a jet on a bed rests on it; free (the last stops'), no"
        " pressure at all and shifted like the rest of the fluid (the consistent step's dry dam"
        " break then failed, its time step collapsing at 0.21 s at dx = 0.02 and at 0.15 s"
        " at dx = 0.01)",
    )
    shift_wall_hold: bool = Field(
        True,
        description="with the consistent gradient and shifting on: fluid within a support of"
        " the free surface that the flow has carried nearer than dx/2 to a wall line (a"
        " vertical wall or a level bed) is shifted back towards it as a full lattice's"
        " Fickian shift would move it (0.36 of the shortfall a step with the default D, at"
        " most 0.1 dx; counted as corrections.shift_wall_hold); false: the shift only never"
        " carries fluid nearer (a contact line's particles then drifted into the paddle and"
        " the end wall, where the box clamp caught them: 24 clamps in the paper's case)",
    )
    position_update: Literal["leapfrog", "trapezoid", "euler"] = Field(
        "leapfrog",
        description="leapfrog: drift dt/2 with u^n, the step's forces at the midpoint,"
        " drift dt/2 with u^n+1 (symplectic, second order); trapezoid: r += dt (u^n +"
        " u^n+1)/2 with the forces at r^n (not symplectic: a still surface's shortest"
        " waves grow); euler: eq. 10, r += dt u^n+1 (symplectic, first order)",
    )
    divergence_free_at: Literal["end", "solve"] = Field(
        "end",
        description="where the projection makes u^n+1 divergence-free: at the step's end"
        " (end: the PPE's source carries -rho det(grad u^n), the area a step's explicit"
        " drift takes from a strained flow, dt^2 det(grad u) a step, so that the step"
        " keeps the fluid's area to second order in dt) or where the PPE is solved"
        " (solve: the last stops'; a wave's strain compresses the water by dt det(grad u)"
        " a second and the wave loses height). Derived for the leapfrog and eq. 10; with"
        " the trapezoid update it halves that error, no more",
    )
    projection_passes: int = Field(
        1,
        ge=1,
        le=4,
        description="projections a step: 1, the paper's one PPE solve; each further pass"
        " projects the divergence u^n+1 still has with the same matrix and one"
        " application of its preconditioner (one V-cycle; Flume.reproject). Needs the"
        " consistent gradient (linear in p) and no density-invariant term. Measured"
        " (README, 'Where the temporal error comes from'): 2 passes take the eps = 0.6"
        " crest's departure from 5.24 to 4.58 % at dx = 0.01 and make it a third as"
        " sensitive to dt, but the paper's case then loses 0.13 % of H a second (0.02"
        " with 1); not the default",
    )
    projection: Literal["approximate", "exact"] = Field(
        "exact",
        description="the projection: approximate (the paper's: one PPE solve with the"
        " Laplacian, whose discrete div(grad) is not the divergence of the discrete"
        " gradient, so u^n+1 keeps about half the divergence the solve was to remove) or"
        " exact: after that solve, up to sph.projection_iterations GMRES iterations on"
        " (dt/rho) div(grad phi) = div u^n+1 - s itself (the source stage's divergence of the"
        " correct stage's gradient), preconditioned by the solve's V-cycle, and u^n+1,"
        " p take grad phi and phi (Flume.project_exactly; README, 'The exact projection')."
        " Needs the consistent gradient, the corrected divergence and no density-invariant"
        " term. exact by default in the consistent scheme; the paper and eq15 schemes"
        " keep approximate",
    )
    projection_iterations: int = Field(
        4,
        ge=1,
        le=8,
        description="GMRES iterations of sph.projection = 'exact', at most (sph.projection_stop)"
        " and never to convergence: on a"
        " particle set div(grad) is nearly singular at the particle scale, and a"
        " converged solve adds velocity the divergence cannot see (at dx = 0.02, 12"
        " iterations changed u by up to 12.5 mm/s in a step, and the placed eps = 0.6"
        " wave blew up with 16: hence at most 8). 4 by the criterion in the README"
        " ('The exact projection'): more move the placed eps = 0.6 crest's slope at the"
        " sweep's dx = 0.01 by less than a tenth of issue 12's 0.3 % of H a second",
    )
    projection_stop: Literal["iterations", "tolerance"] = Field(
        "iterations",
        description="when the exact projection's GMRES stops: iterations (always"
        " sph.projection_iterations) or tolerance (once its residual is within the step's PPE"
        " solve's own bound, solver.rtol x |b|: none in still water, but at eps = 0.1 the"
        " crest then depends on dt). README, 'The exact projection', 'When it stops'",
    )
    gradient_intercept: Literal["fitted", "own"] = Field(
        "fitted",
        description="with the consistent gradient: the value at a fluid particle the"
        " differences p_j - p_i are taken from: the linear least-squares fit through its"
        " neighbours' pressures (fitted: the gradient is the fit's slope, so a particle's"
        " own pressure peak is no slope on a support the surface truncates) or its own p_i"
        " (own: Bonet & Lok's kernel-gradient correction; such a peak pushes its particle"
        " into its neighbours, and near the surface it grew 1.2-1.4 times a step until the"
        " time step collapsed). Both are exact for a linear pressure",
    )
    wall_flow: Literal["neighbour", "wall"] = Field(
        "wall",
        description="what a wall's Neumann row stops over a step: the flow through the wall"
        " line (wall: each fluid neighbour's normal velocity extrapolated to the line along"
        " its velocity gradient) or each fluid neighbour's own normal velocity (neighbour,"
        " the last stops': it holds the first rows still along the normal, raising the"
        " bed the flow feels by ~0.4 dx)",
    )
    free_surface_pressure: Literal["particle", "extrapolated"] = Field(
        "extrapolated",
        description="where the PPE's p = 0 holds: on the surface, dx/2 beyond the"
        " free-surface particles, their pressures extrapolated linearly from the fluid below"
        " (extrapolated: a still tank's pressure within 0.2 %), or at their centres"
        " (particle, the paper: every pressure comes out rho g dx/2 low)",
    )
    particle_viscosity: float = Field(
        PARTICLE_VISCOSITY,
        ge=0,
        le=1,
        description="C of a particle-scale viscosity C h sqrt(g h) (m^2/s, h the smoothing"
        " length): between fluid particles, through the consistent Laplacian (zero for a"
        " linear flow), so that the particle-scale disorder a wave, a paddle or a splash"
        " leaves near the surface dies out (without it, a disordered surface's shortest"
        " waves grow until the run fails); 0: the fluid's viscosity alone, the paper",
    )
    particle_viscosity_walls: bool = Field(
        False,
        description="the particle-scale viscosity acts between fluid and wall particles"
        " too (the eq15 preset's), not between fluid particles only: at a no-slip wall it"
        " is a bed friction the lattice cannot resolve (a Stokes layer sqrt(nu T) is ~1 mm,"
        " under dx), which damps a wave along the flume",
    )
    wall_guard: bool = Field(
        True,
        description="a safeguard, not physics: put a fluid particle that has crossed a wall"
        " line (nearer than dx/2 to its wall particle) back onto it, and clamp fluid dx/4"
        " inside the box (counted in summary.json corrections)",
    )
    shoreline: bool = Field(
        False,
        description="where water meets a wall it rests on (a beach's shoreline): wet walls"
        " carry a surface particle (no splash; its p extrapolated from them), the surface"
        " normal of the surface particles' line, no shift at the shore or into a wall,"
        " the edge out of the walls' no-penetration term (README, 'Beds that are not"
        " flat'); on in the runup case, off by default (the flat-bed cases' numbers were"
        " measured without it)",
    )
    # eq. 15's treatments (gradient = symmetric | difference only)
    hydrostatic_correction: bool = Field(
        False,
        description="eq. 15: on fluid with no free-surface neighbour, eq. 15 applied to p less"
        " its hydrostatic part, whose exact gradient -rho g e_z is added",
    )
    repulsion_cap: float = Field(
        0.0,
        ge=0,
        le=1000,
        description="eq. 15: the most pressure, in rho g dx, that its own-pressure term (its"
        " repulsion, 2 p_i grad C_i) carries (0: no cap, the paper; uncapped, the square"
        " lattice of a still tank shears along its diagonals at depth)",
    )
    surface_pressure_gradient: Literal["mirrored", "kernel"] = Field(
        "mirrored",
        description="eq. 15 on free-surface particles: the normal part doubled, the missing"
        " half support mirrored with p antisymmetric about the surface (mirrored), or the"
        " plain kernel sum (kernel, the paper: still water's top row falls at ~g/2)",
    )

    @model_validator(mode="after")
    def _passes_need_a_linear_gradient(self):
        # a further pass corrects u with grad phi, which is the correction only where the
        # gradient is linear in p (eq. 15's hydrostatic correction, repulsion cap and wall
        # floor are not) and where the first solve's right-hand side was the divergence
        # alone (the density-invariant term is left out of the pass's)
        if self.projection_passes > 1 and (
            self.gradient != "consistent" or self.density_correction > 0
        ):
            raise ValueError(
                "sph.projection_passes > 1 needs sph.gradient = 'consistent' and"
                " sph.density_correction = 0"
            )
        lacks = exact_projection_lacks(self)
        if lacks and lacks != ["projection_passes"]:
            raise ValueError(
                "sph.projection = 'exact' (the consistent scheme's default) needs"
                " sph.gradient = 'consistent', sph.divergence = 'corrected' and"
                " sph.density_correction = 0; with the others set sph.projection ="
                " 'approximate'"
            )
        if lacks:
            raise ValueError(
                "sph.projection = 'exact' (the consistent scheme's default) and"
                " sph.projection_passes > 1 both project u^n+1 again: pick one (with"
                " passes, set sph.projection = 'approximate')"
            )
        return self

    @model_validator(mode="before")
    @classmethod
    def _preset(cls, data: Any) -> Any:
        if isinstance(data, dict):
            scheme = data.get("scheme", "consistent")
            if isinstance(scheme, str) and scheme in SCHEMES:
                data = {**SCHEMES[scheme], **data}
            form = data.get("shifting_form", "step")
            if "shifting" not in data and form in SHIFTING_A:
                data = {**data, "shifting": SHIFTING_A[form]}
        return data


def exact_projection_lacks(s) -> list[str]:
    """The keys whose values keep sph.projection = "exact" from running, for ``s`` an SPH
    section or a :class:`~isphflume.physics.Physics` (the same names); [] when it can
    run or is off.  It needs the consistent gradient (linear in p), the corrected
    divergence (the pair coefficients' operator), no density-invariant term (its
    right-hand side is the divergence alone) and one projection pass (it replaces the
    further passes)."""
    if s.projection != "exact":
        return []
    needs = (
        ("gradient", s.gradient == "consistent"),
        ("divergence", s.divergence == "corrected"),
        ("density_correction", s.density_correction == 0),
        ("projection_passes", s.projection_passes == 1),
    )
    return [key for key, ok in needs if not ok]
