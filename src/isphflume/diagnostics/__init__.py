"""Diagnostics the simulation loop computes from particle arrays (pure numpy, SI units)."""

from isphflume.diagnostics.solitary import (
    crest,
    crest_fit,
    decay_coefficient,
    fit_celerity,
    gauge_elevation,
    profile_rms_error,
    surface_elevation,
    velocity_profile,
    velocity_profile_error,
)

__all__ = [
    "crest",
    "crest_fit",
    "decay_coefficient",
    "fit_celerity",
    "gauge_elevation",
    "profile_rms_error",
    "surface_elevation",
    "velocity_profile",
    "velocity_profile_error",
]
