"""Bathymetry: a bed that is not flat, as a case file gives it, and its checks.

``[bed]`` holds either a piecewise-linear ``profile = [[x, z], ...]`` (m: x from the
paddle's rest position, z up from the bed at the paddle) or the plane-beach shorthand
``slope`` (rise over run, e.g. 1/19.85) and ``toe`` (where the beach starts, m); neither
means the flat bed.  :func:`bed_profile` turns either into the profile's vertices from
x = 0 to the channel's end; :func:`check_profile` says in one line what makes a profile
one the flume cannot build (:func:`isphflume.geometry.bed_flume` builds the rest).
"""

from __future__ import annotations

import numpy as np
from pydantic import Field, field_validator

from .settings import Section

__all__ = ["MAX_SLOPE", "MIN_SEGMENT_CELLS", "Bed", "bed_profile", "check_profile"]

#: the steepest bed face (|dz/dx|) the lattice carries: beyond 45 degrees the fluid's
#: dx lattice meets the face in steps more than one particle tall
MAX_SLOPE = 1.0
#: the shortest segment, in dx: fewer than two wall particles do not resolve its normal
MIN_SEGMENT_CELLS = 2.0


class Bed(Section):
    """The flume's bed: a piecewise-linear profile, a plane beach, or flat (the default)."""

    profile: list[list[float]] = Field(
        [],
        description="piecewise-linear bed [[x, z], ...], m: x from the paddle's rest position"
        " (0 first, the channel's end last, increasing), z up from the bed at the paddle"
        " (0 first); [] with slope = 0: a flat bed",
    )
    slope: float = Field(
        0.0, ge=0, le=MAX_SLOPE, description="a plane beach: rise over run (0: none)"
    )
    toe: float = Field(
        0.0, ge=0, description="where the plane beach starts, m from the paddle's rest position"
    )

    @field_validator("profile")
    @classmethod
    def _pairs(cls, points: list[list[float]]) -> list[list[float]]:
        if any(len(p) != 2 for p in points):
            raise ValueError("every point must be a pair [x, z] in metres")
        return points

    @property
    def flat(self) -> bool:
        """No profile and no beach: the flat lattice bed."""
        return not self.profile and self.slope == 0.0


def bed_profile(bed: Bed, length: float) -> np.ndarray:
    """The bed's vertices [[x, z], ...] (m) from x = 0 to ``length``: the profile as given,
    or the plane beach [[0, 0], [toe, 0], [length, slope (length - toe)]]."""
    if bed.profile:
        return np.asarray(bed.profile, dtype=float)
    if bed.slope > 0:
        toe = bed.toe
        points = [[0.0, 0.0], [toe, 0.0]] if toe > 0 else [[0.0, 0.0]]
        return np.asarray([*points, [length, bed.slope * (length - toe)]], dtype=float)
    return np.asarray([[0.0, 0.0], [length, 0.0]])


def check_profile(bed: Bed, length: float, height: float, dx: float) -> None:
    """Raise ValueError (one line naming the key) when the bed cannot be built: the profile
    and the beach both given, a profile that does not start at [0, 0], is not increasing
    in x, does not end at the channel's end ``length`` (m), dips below 0 or reaches the
    wall ``height`` (m), has a segment steeper than :data:`MAX_SLOPE` or shorter than
    :data:`MIN_SEGMENT_CELLS` dx, or a level segment between two lattice rows (still water
    over a level shelf at 2.5 dx ran at 0.66 m/s within 1.3 s at dx = 0.04, against
    1.5e-4 m/s at 2 dx); a beach whose toe is outside the channel."""
    if bed.profile and bed.slope > 0:
        raise ValueError("bed.profile and bed.slope exclude each other: give one")
    if bed.slope > 0 and not 0 <= bed.toe < length - MIN_SEGMENT_CELLS * dx:
        raise ValueError(
            f"bed.toe = {bed.toe} must lie in the channel, before its end at {length:g} m"
        )
    if bed.flat:
        return
    p = bed_profile(bed, length)
    key = "bed.profile" if bed.profile else "bed.slope"
    if p.shape[0] < 2:
        raise ValueError("bed.profile needs at least two points [x, z]")
    if bed.profile and (p[0, 0] != 0.0 or p[0, 1] != 0.0):
        raise ValueError(f"bed.profile starts at {p[0].tolist()}: it must start at [0, 0]")
    dxs = np.diff(p[:, 0])
    if np.any(dxs <= 0):
        i = int(np.flatnonzero(dxs <= 0)[0])
        raise ValueError(
            f"bed.profile is not increasing in x: x = {p[i + 1, 0]:g} m follows {p[i, 0]:g} m"
        )
    if abs(p[-1, 0] - length) > 1e-9 * max(1.0, length):
        raise ValueError(
            f"bed.profile ends at x = {p[-1, 0]:g} m: it must end at the channel's end,"
            f" x = {length:g} m (flume.length_factor * flume.depth)"
        )
    if np.any(p[:, 1] < 0):
        raise ValueError(f"{key}: the bed dips below z = 0 (the bed at the paddle)")
    top = float(p[:, 1].max())
    if top >= height:
        raise ValueError(
            f"{key}: the bed reaches z = {top:g} m, above the walls ({height:g} m tall)"
        )
    steep = np.abs(np.diff(p[:, 1]) / dxs)
    if np.any(steep > MAX_SLOPE * (1 + 1e-12)):
        i = int(np.argmax(steep))
        raise ValueError(
            f"{key}: the segment from x = {p[i, 0]:g} m to {p[i + 1, 0]:g} m rises"
            f" {steep[i]:.3g} m per m, steeper than the lattice carries ({MAX_SLOPE:g})"
        )
    level = np.diff(p[:, 1]) == 0
    cells = p[:-1, 1] / dx
    off = level & (np.abs(cells - np.round(cells)) > 1e-6)
    if np.any(off):
        i = int(np.flatnonzero(off)[0])
        raise ValueError(
            f"{key}: the level segment from x = {p[i, 0]:g} m to {p[i + 1, 0]:g} m lies at"
            f" z = {p[i, 1]:g} m, not a whole number of resolution.dx = {dx:g} m (the fluid's"
            " lattice would leave a void over it)"
        )
    seg = np.hypot(dxs, np.diff(p[:, 1]))
    if np.any(seg < MIN_SEGMENT_CELLS * dx):
        i = int(np.argmin(seg))
        raise ValueError(
            f"{key}: the segment from x = {p[i, 0]:g} m to {p[i + 1, 0]:g} m is"
            f" {seg[i]:.3g} m long, shorter than {MIN_SEGMENT_CELLS:g} dx = "
            f"{MIN_SEGMENT_CELLS * dx:g} m (resolution.dx): its normal is not resolved"
        )
