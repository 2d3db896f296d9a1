"""The case file's common sections: the fluid, the resolution, the time step, the PPE
solver and the outputs (every key, its meaning, unit, range and default), with the keys
of them that an SPH scheme fills in (:data:`SCHEME_SECTIONS`); the ``[sph]`` section is
:mod:`.settings_sph`'s.  :mod:`.config` assembles them, with each kind's own sections,
into a :class:`~isphflume.config.Case` and reads case files into it.  Units: SI.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

__all__ = [
    "Section",
    "Fluid",
    "Resolution",
    "Time",
    "Solver",
    "Output",
    "SCHEME_SECTIONS",
]


class Section(BaseModel):
    """A table of a case file: strict, frozen, every float finite."""

    # strict: no bool -> number, no str -> number and no float -> int coercion (an int is
    # still a valid float); allow_inf_nan=False: every float field must be finite.
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


class Fluid(Section):
    density: float = Field(1000.0, gt=0, description="rho, kg/m^3")
    viscosity: float = Field(1.0e-6, ge=0, description="kinematic viscosity nu, m^2/s")
    gravity: float = Field(9.81, ge=0, description="g, m/s^2, acting in -z")


class Resolution(Section):
    dx: float = Field(0.02, gt=0, description="initial particle spacing, m")
    h_over_dx: float = Field(1.3, ge=1.0, le=2.5, description="smoothing length h / dx")
    dummy_layers: int = Field(3, ge=1, le=6, description="layers of dummy particles behind walls")


class Time(Section):
    end: float = Field(1.0, gt=0, description="simulated end time, s")
    cfl: float = Field(
        0.25,
        gt=0,
        le=1.0,
        description="coefficient of h/|u|max (eq. 20); it sets dt in the solitary cases. With"
        " cfl = force = 0.5 the paper's case takes 1190 steps instead of 1605, every measure"
        " within a tenth of issue 12's tolerances of 0.25's, but in the eps sweep at"
        " dx = 0.01 the crest's slope moves by up to 0.048 % of H a second and the box"
        " clamps grow to 57 a run (README, 'The time step and the shift's coefficient',"
        " session 22)",
    )
    viscous: float = Field(0.125, gt=0, le=1.0, description="coefficient of h^2/nu (eq. 20)")
    force: float = Field(
        0.25,
        gt=0,
        le=1.0,
        description="coefficient of sqrt(h/|f|) (eq. 20); 0.25 with cfl 0.25 and viscous"
        " 0.125 are Morris, Fox & Zhu's (1997) three coefficients. The paper's case at"
        " dx = 0.008 took 1678 steps instead of 3200 with 0.1, its celerity, height at"
        " formation and profile within 0.2 % of H of 0.1's (README, Speed)",
    )
    dt_max: float = Field(0.01, gt=0, description="upper bound on the time step, s")
    dt_min: float = Field(1.0e-7, gt=0, description="a step below this is a blow-up, s")


class Solver(Section):
    ppe: Literal["cg", "bicgstab", "gmres"] = "bicgstab"
    preconditioner: Literal["jacobi", "amg"] = "amg"
    rtol: float = Field(
        1.0e-4,
        gt=0,
        lt=1,
        description="relative residual of the PPE solve (1e-4, 1e-5, 1e-6 and 1e-8 gave the"
        " same wave within its run-to-run spread at dx = 0.01; 1e-4 in 4.9 iterations a"
        " step, 1e-6 in 7.8)",
    )
    maxiter: int = Field(500, ge=1, description="Krylov iterations before the solve fails")
    amg_rebuild_iterations: int = Field(
        4,
        ge=1,
        description="rebuild the AMG hierarchy when a solve takes more iterations (and more"
        " than 1.5 times those of the first solve after the last build; with gmres the least"
        " of the first 3); the answers differ within rtol. The paper's case at dx = 0.008"
        " over its first 3 s (one thread, the step of session 12): 3, 4, 5 and 12 took"
        " 2.38, 2.60, 2.72 and 4.54 iterations a step with 17, 14, 13 and 6"
        " builds, the solve 36.8, 32.3, 35.9 and 54.7 ms a step; 4 is the cheapest. The"
        " iterations are bicgstab's (two V-cycles each): with ppe = gmres (one V-cycle"
        " each) the limit is twice this number of its iterations. Same case, gmres: 2, 3"
        " and 4 took 2.92, 3.57 and 4.12 V-cycles a step with 25, 16 and 14 builds, the"
        " solve 21.0-21.7, 22.1-23.3 and 25.0-26.2 ms a step (bicgstab with 4: 4.50"
        " V-cycles, 15 builds, 25.7-26.1 ms; two runs each, README, The pressure solve)",
    )
    first_guess: Literal["last", "extrapolated"] = Field(
        "extrapolated",
        description="where a PPE solve starts: the pressure extrapolated from the last two"
        " (2 p^n - p^(n-1)), or the last pressure; the answers differ within rtol. The"
        " paper's case at dx = 0.008 over 10 s (force coefficient 0.25, two threads): 4.92"
        " iterations a step instead of 6.62, the same 1678 steps, 136.6 s wall instead of"
        " 158.3, its celerity, heights and profile errors within 0.03 % of H of last's."
        " With the force coefficient 0.1 (dt then read the pressure) it had taken 2051"
        " steps instead of 2003 over 10 s at dx = 0.02",
    )
    smoother_blocks: Literal["rows", "tiles"] = Field(
        "rows",
        description="the 16 blocks of the PPE solve's Gauss-Seidel smoother on the finest"
        " level: contiguous ranges of the particle numbering (rows of the lattice, which cut"
        " each row from its neighbours above and below), or tiles of the water of about"
        " equal particle counts (16 strips along a flume). Tiles halve the paper case's"
        " iterations and cut its AMG builds from 56 to 1, but the exact projection's fixed"
        " iterations then apply an older hierarchy: the eps = 0.6 wave's crest departed"
        " 2.26 % instead of 1.89 % (README, The pressure solve)",
    )


#: what sph.scheme fills in of the other sections' keys a case leaves out, so that the
#: presets run as at the stops that made them: the step of eq. 15 blows a still tank up
#: within 0.12 s with the force coefficient 0.25 (measured at the stop that introduced
#: it), so its schemes keep 0.1, and the PPE starts from the last pressure (the
#: extrapolated start moved eq15's wet-bed bore from +3.6 % to +11.9 % of Stoker's speed
#: at dx = 0.01: a chaotic flow, the answers differing within rtol each step)
_EARLIER_STOPS = {
    "time": {"force": 0.1},
    "solver": {"first_guess": "last", "amg_rebuild_iterations": 12, "smoother_blocks": "rows"},
}
SCHEME_SECTIONS: dict[str, dict[str, dict[str, Any]]] = {
    "paper": _EARLIER_STOPS,
    "eq15": _EARLIER_STOPS,
}


class Output(Section):
    snapshot_interval: float = Field(0.1, gt=0, description="simulated seconds between .vtu files")
    vtk: bool = True
    figures: bool = True
    diagnostics_interval: float = Field(
        0.02, gt=0, description="simulated seconds between diagnostic samples"
    )
    checkpoint_interval: float = Field(
        1.0,
        gt=0,
        description="simulated seconds between checkpoints (checkpoint.json and its .npz)",
    )
    checkpoint_wall: float = Field(
        120.0, gt=0, description="wall seconds after which a checkpoint is written anyway"
    )
