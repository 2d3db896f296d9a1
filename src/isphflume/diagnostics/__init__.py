"""Diagnostics the simulation loop computes from particle arrays (pure numpy, SI units).

Everything in :mod:`isphflume.diagnostics.solitary` is available from here.
"""

from isphflume.diagnostics import solitary
from isphflume.diagnostics.solitary import *  # noqa: F403

__all__ = list(solitary.__all__)
