"""The numbers a step needs, resolved once when the flume is built.

:class:`Physics` is taken from a :class:`~isphflume.config.Case` (:meth:`Physics.from_case`:
its ``resolution``, ``fluid`` and ``sph`` sections, the ``scheme`` preset already filled
in); every option of :meth:`isphflume.model.Flume.step` is one of its fields.  Units: SI
(m, s, kg/m^3, m^2/s, m/s^2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Physics:
    """The numbers a step needs (taken from a :class:`~isphflume.config.Case`); the
    defaults are the consistent scheme's (see :mod:`isphflume.config`)."""

    dx: float
    h: float
    density: float = 1000.0
    viscosity: float = 1.0e-6  # the fluid's, m^2/s
    # C of nu_p = C h sqrt(g h), see nu: 0 here, settings_sph.PARTICLE_VISCOSITY in a case
    particle_viscosity: float = 0.0
    particle_viscosity_walls: bool = False  # nu_p through eq. 18 at every pair (eq15)
    gravity: float = 9.81
    free_surface_threshold: float = 1.75
    free_surface_scan: bool = True
    free_surface_direct: float = 1.5
    free_surface_walls: str = "wet"
    gradient: str = "consistent"
    dummy_pressure: str = "hydrostatic"
    wall_slip: str = "no-slip"
    density_correction: float = 0.0
    shifting: float = 0.5  # A of the shift's D (shifting.diffusion)
    shifting_form: str = "step"  # D = A h^2 a step (step) or A h |u| dt (speed)
    surface_shift: bool = True
    shift_wall_hold: bool = True  # the shift holds the fluid dx/2 off a wall line
    splash: str = "walls"  # a splash feels the walls' pressure, unshifted; "free": none
    divergence: str = "corrected"
    surface_offset: str = "stretched"
    position_update: str = "leapfrog"
    wall_flow: str = "wall"
    divergence_free_at: str = "end"
    projection_passes: int = 1  # PPE projections a step (Flume.reproject after the first)
    projection: str = "exact"  # or "approximate": Flume.project_exactly after the solve
    projection_iterations: int = 4  # GMRES iterations of the exact projection (at most)
    projection_stop: str = "iterations"  # or "tolerance": stop at the solve's own bound
    gradient_intercept: str = "fitted"
    free_surface_pressure: str = "extrapolated"
    wall_guard: bool = True
    shoreline: bool = False
    # eq. 15's treatments (gradient = symmetric | difference)
    surface_pressure_gradient: str = "mirrored"
    hydrostatic_correction: bool = False
    repulsion_cap: float = 0.0

    @property
    def nu(self) -> float:
        """The viscosity of eq. 18, m^2/s: the fluid's plus a particle-scale one,
        C h sqrt(g h), which vanishes as h^1.5 with refinement (sph.particle_viscosity)."""
        return self.viscosity + self.nu_particle

    @property
    def nu_particle(self) -> float:
        """The particle-scale viscosity C h sqrt(g h), m^2/s (sph.particle_viscosity)."""
        return self.particle_viscosity * self.h * np.sqrt(self.gravity * self.h)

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
            particle_viscosity_walls=s.particle_viscosity_walls,
            gravity=case.fluid.gravity,
            free_surface_threshold=s.free_surface_threshold,
            free_surface_scan=s.free_surface_scan,
            free_surface_direct=min(s.free_surface_direct, s.free_surface_threshold),
            free_surface_walls=s.free_surface_walls,
            gradient=s.gradient,
            dummy_pressure=s.dummy_pressure,
            wall_slip=s.wall_slip,
            density_correction=s.density_correction,
            shifting=s.shifting,
            shifting_form=s.shifting_form,
            surface_shift=s.surface_shift,
            shift_wall_hold=s.shift_wall_hold,
            splash=s.splash,
            divergence=s.divergence,
            surface_offset=s.surface_offset,
            position_update=s.position_update,
            wall_flow=s.wall_flow,
            divergence_free_at=s.divergence_free_at,
            projection_passes=s.projection_passes,
            projection=s.projection,
            projection_iterations=s.projection_iterations,
            projection_stop=s.projection_stop,
            gradient_intercept=s.gradient_intercept,
            free_surface_pressure=s.free_surface_pressure,
            wall_guard=s.wall_guard,
            shoreline=s.shoreline,
            surface_pressure_gradient=s.surface_pressure_gradient,
            hydrostatic_correction=s.hydrostatic_correction,
            repulsion_cap=s.repulsion_cap,
        )


__all__ = ["Physics"]
