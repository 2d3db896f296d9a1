"""Particles: a struct of flat arrays. Data only; the physics lives in ``sph`` and ``model``.

Kinds (``kind``): FLUID = 0, WALL = 1 (wall or paddle particles, solved in the PPE with
a prescribed velocity), DUMMY = 2 (the layers behind a wall; each is linked to one wall
particle, ``link``, whose pressure and velocity it takes).  Units: m, m/s, Pa.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .indices import unsigned

FLUID = 0
WALL = 1
DUMMY = 2

KIND_NAMES = {FLUID: "fluid", WALL: "wall", DUMMY: "dummy"}


@dataclass
class Particles:
    """State of every particle, one entry per particle in each array.

    x, z : positions, m (z upward from the bed)
    u, w : velocity components, m/s
    p    : pressure, Pa
    kind : FLUID, WALL or DUMMY (int8)
    link : for a DUMMY, the index of its WALL particle; for the others, their own index
    moving : True for wall/dummy particles that move with the paddle
    free_surface : True where the last step marked the particle free surface (its p is 0,
                   or extrapolated to 0 on the surface dx/2 beyond it)
    div_r : the last computed divergence of position (free-surface criterion)
    """

    x: np.ndarray
    z: np.ndarray
    u: np.ndarray
    w: np.ndarray
    p: np.ndarray
    kind: np.ndarray
    link: np.ndarray
    moving: np.ndarray
    free_surface: np.ndarray = field(default=None)  # type: ignore[assignment]
    div_r: np.ndarray = field(default=None)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        n = self.x.size
        if self.free_surface is None:
            self.free_surface = np.zeros(n, dtype=np.bool_)
        if self.div_r is None:
            self.div_r = np.full(n, 2.0)
        for name in ("x", "z", "u", "w", "p"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name), dtype=np.float64))
        self.kind = np.ascontiguousarray(self.kind, dtype=np.int8)
        link = np.ascontiguousarray(self.link)
        if link.dtype.kind not in "iu" or (link.size and (link.min() < 0 or link.max() >= n)):
            raise ValueError(f"Particles.link must be integers indexing the {n} particles")
        # unsigned: the pair loops read u[link[j]] faster (:mod:`.indices`; the
        # paper's step 0.92 of int64's, the same bits)
        self.link = unsigned(link)
        self.moving = np.ascontiguousarray(self.moving, dtype=np.bool_)
        for name in ("z", "u", "w", "p", "kind", "link", "moving", "free_surface", "div_r"):
            if getattr(self, name).shape != (n,):
                raise ValueError(
                    f"Particles.{name} has shape {getattr(self, name).shape}, not ({n},)"
                )

    @property
    def n(self) -> int:
        return self.x.size

    @property
    def fluid(self) -> np.ndarray:
        """Boolean mask of fluid particles."""
        return self.kind == FLUID

    def copy(self) -> Particles:
        return Particles(**{k: np.copy(v) for k, v in self.__dict__.items()})

    def arrays(self) -> dict[str, np.ndarray]:
        """Every array by name (for output and checkpoints)."""
        return dict(self.__dict__)
