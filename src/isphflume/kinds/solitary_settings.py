"""The solitary kind's settings tables: ``[flume]`` (the channel), ``[wave]`` (the target
wave, how it gets into the flume) and ``[measure]`` (gauges, snapshots, profile
stations).  :mod:`isphflume.kinds.solitary` registers them (and the runup kind reuses
them).  Units: m, s.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, ValidationInfo, field_validator

from ..settings import Section

__all__ = [
    "Flume",
    "Measure",
    "Wave",
    "wall_height_factor",
    "warn_if_overtopped",
    "WALL_RUNUP_MARGIN",
    "WALL_HEIGHT_MIN",
]


class Flume(Section):
    """The wave channel: a piston paddle at x = 0, a vertical wall at its far end."""

    depth: float = Field(0.2, gt=0, description="still water depth h, m")
    length_factor: float = Field(50.0, gt=2, description="channel length / h")
    height_factor: float | Literal["auto"] = Field(
        "auto",
        description="wall height / h; auto: max(2, 1 + 1.5 R/h), R Su & Mirie's (1980) run-up"
        " of the wave on the end wall (2 for eps <= 0.3, 3.31 at eps = 0.6), so that the wave"
        " does not overtop the wall (at eps = 0.6 a 2 h wall was overtopped, the box clamp"
        " standing in for the missing wall)",
    )
    absorber_wavelengths: float = Field(
        0.0,
        ge=0,
        description="length of a damping zone before the end wall, in the target wave's"
        " effective wavelengths 2 pi h / alpha (isphflume.absorber; 0: none, the wall"
        " reflects the wave)",
    )

    @field_validator("height_factor", mode="before")
    @classmethod
    def _auto_or_above_one(cls, value):
        if value == "auto":
            return value
        try:
            number = float(value)
        except (TypeError, ValueError):
            number = None
        if number is None or not number > 1:
            raise ValueError('"auto" or a number greater than 1 (the walls above the water)')
        return number


class Wave(Section):
    """The target solitary wave, made by Goring's piston paddle or placed in the flume."""

    epsilon: float = Field(0.3, gt=0, le=0.78, description="H/h")
    order: Literal[1, 3] = Field(
        3, description="theory of the target wave: 3 (Grimshaw) or 1 (Boussinesq)"
    )
    start_fraction: float = Field(
        0.002, gt=0, lt=0.5, description="paddle starts where eta = this fraction of H"
    )
    paddle: Literal["theory", "exact"] = Field(
        "theory",
        description="the wave Goring's paddle follows (or, with generation = initial, the"
        " wave placed in the flume): theory (wave.order's, Grimshaw's at"
        " 3, as the paper) or exact (the exact solitary wave of height eps h,"
        " theory.exact: Grimshaw's series sweeps 0.6 % less volume at eps = 0.3 and 3.3 %"
        " less at 0.6, the volume of exact waves 1.2 % and 7.9 % lower); the flume is"
        " compared with wave.order's theory either way",
    )
    generation: Literal["paddle", "initial"] = Field(
        "paddle",
        description="how the wave gets into the flume: paddle (Goring's piston, as the"
        " paper) or initial (placed at t = 0 with its crest at wave.initial_crest, its"
        " surface eta and its velocity u, w: the lattice's columns stretched by"
        " (h + eta)/h, geometry.wave_columns; the paddle stays still; the bed level under"
        " the wave)",
    )
    initial_crest: float = Field(
        0.0,
        ge=0,
        description="with generation = initial: the crest's x at t = 0, m from the paddle;"
        " 0: max(5 h, 4 h/alpha), where the wave's tail has fallen to about 1e-3 H at the"
        " paddle; profile stations behind it are not read",
    )


class Measure(Section):
    """What the solitary-wave case records besides the fields (gauges, snapshots, profiles)."""

    gauges: list[float] = Field(
        [2.0, 4.0, 6.0, 8.0],
        description="wave-gauge positions, m from the paddle's initial position (ascending)",
    )
    snapshot_times: list[float] = Field(
        [1.0, 3.0, 5.0], description="times of the free-surface snapshots, s (ascending)"
    )
    profile_stations: list[float] = Field(
        [2.0, 3.0],
        description="velocity-profile stations, m from the paddle's initial position (ascending)",
    )
    profile_time: float = Field(
        1.5,
        gt=0,
        description="velocity profiles are taken when the crest reaches each station,"
        " not before this time, s (with the paddle; a placed wave's from t = 0)",
    )
    reflection_cutoff: bool = Field(
        True,
        description="end the crest's celerity fit and height-since-formation series when the"
        " crest first comes within two half-widths (h/alpha) of the far wall",
    )

    @field_validator("gauges", "snapshot_times", "profile_stations")
    @classmethod
    def _ascending(cls, values: list[float], info: ValidationInfo) -> list[float]:
        # entries are finite already (allow_inf_nan=False reaches list items)
        if info.field_name == "snapshot_times":
            if any(v <= 0 for v in values):
                raise ValueError("every entry must be > 0 s")
        elif any(v < 0 for v in values):
            raise ValueError("every entry must be >= 0 m")
        if any(b <= a for a, b in zip(values, values[1:], strict=False)):
            raise ValueError("entries must be strictly ascending")
        return values


#: with flume.height_factor = "auto" the walls rise this many times the run-up R that
#: Su & Mirie's theory gives the wave on the end wall above the still level (their
#: third-order R falls below the full solution at larger eps, Cooker et al. 1997), and
#: at least WALL_HEIGHT_MIN h
WALL_RUNUP_MARGIN = 1.5
WALL_HEIGHT_MIN = 2.0


def wall_height_factor(case) -> float:
    """The walls' height over h: flume.height_factor, or with "auto" max(WALL_HEIGHT_MIN,
    1 + WALL_RUNUP_MARGIN R/h), R/h :func:`~isphflume.theory.wall.su_mirie_runup`."""
    from ..theory.wall import su_mirie_runup

    f = case.flume
    if f.height_factor != "auto":
        return float(f.height_factor)
    return _auto_height(su_mirie_runup(case.wave.epsilon))


def _auto_height(runup: float) -> float:
    """flume.height_factor = "auto" for a run-up R/h on the end wall."""
    return max(WALL_HEIGHT_MIN, 1.0 + WALL_RUNUP_MARGIN * runup)


def warn_if_overtopped(case) -> None:
    """Log a warning when a flume.height_factor given by hand puts the walls below the
    run-up Su & Mirie's theory gives the wave on the end wall (the fluid above a wall's
    top meets no wall particle, only the box clamp)."""
    import logging

    from ..theory.wall import su_mirie_runup

    f = case.flume
    runup = su_mirie_runup(case.wave.epsilon)
    top = 1.0 + runup
    if f.height_factor != "auto" and f.height_factor < top:
        logging.getLogger("isphflume").warning(
            "flume.height_factor = %g is below the wave's run-up on the end wall"
            " (Su & Mirie: %.3g h above the bed): the wave will overtop the wall,"
            ' where only the box clamp holds the fluid in; "auto" gives %.3g',
            f.height_factor, top, _auto_height(runup),
        )  # fmt: skip


def warn_if_exact_on_a_slope(case) -> None:
    """Log a warning when the exact projection (the consistent scheme's default) runs over a
    bed that is not flat: on the run-up case's beach it made energy (E - W +196 % of the
    paddle's work against +9.9 % with the approximate projection, README 'Run-up on a
    beach'), from rows by the sloping wall; the built-in runup case sets the approximate
    one."""
    import logging

    if case.sph.projection == "exact" and not case.bed.flat:
        logging.getLogger("isphflume").warning(
            "sph.projection = 'exact' over a bed that is not flat: on the run-up case's"
            " beach it made energy (README, 'Run-up on a beach'); the built-in runup case"
            " sets sph.projection = 'approximate'"
        )
