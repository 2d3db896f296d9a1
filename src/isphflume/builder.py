"""A case -> its flume: the kind's particles, paddle and absorbing zone, the physics
(:meth:`~isphflume.physics.Physics.from_case`) and the pressure solver (the case's
``solver`` section), the first link of case -> particles -> step.  :func:`build` is
what :func:`isphflume.simulation.run` steps (importable from there as before)."""

from __future__ import annotations

from .config import Case
from .model import Flume, Physics
from .sph.pressure_solver import PressureSolver


def build(case: Case) -> Flume:
    """The flume of a case: its kind's particles and paddle, the physics and the pressure
    solver."""
    kind = case.spec
    particles, paddle = kind.particles(case), kind.paddle(case)
    s = case.solver
    solver = PressureSolver(
        method=s.ppe,
        preconditioner=s.preconditioner,
        rtol=s.rtol,
        maxiter=s.maxiter,
        rebuild_iterations=s.amg_rebuild_iterations,
        first_guess=s.first_guess,
        smoother_blocks=s.smoother_blocks,
    )
    return Flume(
        particles, Physics.from_case(case), solver, paddle=paddle, absorber=kind.absorber(case)
    )


__all__ = ["build"]
