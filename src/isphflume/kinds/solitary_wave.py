"""The solitary kind's target wave and its paddle, read from a case: the wave of
``wave.order``'s theory (:func:`wave_of`) or the one ``wave.paddle`` names
(:func:`target_of`; the exact wave up to :data:`EXACT_EPSILON_MAX`), where a placed wave's
crest starts (:func:`initial_crest`), Goring's paddle motion for it (:func:`paddle_of`)
and the theory's numbers for a case with their labels (:func:`theory_numbers`,
:data:`THEORY_KEYS`).  :mod:`isphflume.kinds.solitary` builds the flume and its paddle
from them; the probe, the figures and the records compare against them.  Units: m, s, m/s.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..config import Case
    from ..theory.solitary import SolitaryWave

__all__ = [
    "EXACT_EPSILON_MAX",
    "THEORY_KEYS",
    "initial_crest",
    "paddle_of",
    "target_of",
    "theory_numbers",
    "wave_of",
]


def wave_of(case: Case) -> SolitaryWave:
    """The target solitary wave of a solitary case (theory.solitary)."""
    from ..theory.solitary import SolitaryWave

    return SolitaryWave(case.flume.depth, case.wave.epsilon, case.wave.order, case.fluid.gravity)


#: the highest wave theory.exact is used for as a paddle's target (H/h)
EXACT_EPSILON_MAX = 0.75


def target_of(case: Case):
    """The wave ``wave.paddle`` names: wave.order's theory (:func:`wave_of`) or the exact
    wave (theory.exact.ExactSolitaryWave)."""
    if case.wave.paddle == "exact":
        from ..theory.exact import ExactSolitaryWave

        return ExactSolitaryWave(case.flume.depth, case.wave.epsilon, case.fluid.gravity)
    return wave_of(case)


def initial_crest(case: Case) -> float:
    """Where the crest of a placed wave (wave.generation = "initial") is at t = 0, m."""
    if case.wave.initial_crest > 0:
        return case.wave.initial_crest
    h = case.flume.depth
    return max(5.0 * h, 4.0 * h / wave_of(case).alpha)


def paddle_of(case: Case):
    """Goring's paddle motion of a solitary case (theory.wavemaker.paddle_motion), driven
    by the wave ``wave.paddle`` names: wave.order's theory or the exact wave; with
    wave.generation = "initial", the still paddle of that wave placed at
    :func:`initial_crest` (theory.wavemaker.placed_wave)."""
    from ..theory.wavemaker import paddle_motion, placed_wave

    target = target_of(case)
    if case.wave.generation == "initial":
        return placed_wave(target, initial_crest(case))
    return paddle_motion(target, case.wave.start_fraction)


def theory_numbers(case: Case, epsilon: float | None = None) -> dict[str, float]:
    """Grimshaw's wave and Goring's paddle for ``case`` (at ``epsilon`` if given):
    :func:`isphflume.theory.cli.summarise` with the case's depth, order and gravity."""
    from ..theory.cli import summarise

    eps = case.wave.epsilon if epsilon is None else epsilon
    return summarise(
        case.flume.depth, eps, case.wave.order, case.wave.start_fraction, case.fluid.gravity
    )


THEORY_KEYS = (
    ("celerity", "celerity C", "m/s"),
    ("froude", "Froude number F = C/sqrt(gh)", "-"),
    ("alpha", "alpha", "-"),
    ("height", "wave height H", "m"),
    ("stroke", "paddle stroke", "m"),
    ("paddle_velocity_max", "peak paddle velocity", "m/s"),
    ("duration", "paddle motion duration", "s"),
    ("decay_coefficient", "decay coefficient 2 alpha", "-"),
)
