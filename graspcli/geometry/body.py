"""The body protocol every object geometry implements."""
from __future__ import annotations

from typing import Protocol, runtime_checkable

from graspcli.typed import ArrayLike, FloatArray


@runtime_checkable
class Body(Protocol):
    """A rigid body's surface, in its own frame [m].

    ``dim`` is 3 (spatial) or 2 (planar outline).
    """

    dim: int

    @property
    def kind(self) -> str: ...

    @property
    def centroid(self) -> FloatArray:
        """Centre of mass at uniform density (d,) [m]."""

    @property
    def diagonal(self) -> float:
        """Length of the bounding-box diagonal [m]."""

    def surface_distance(self, points: ArrayLike) -> FloatArray:
        """Unsigned distance of each (n, d) point to the surface (n,) [m]."""

    def max_distance(self, point: ArrayLike) -> float:
        """Largest distance from ``point`` to the surface [m]."""

    def describe(self) -> dict:
        """A JSON-able description for reports."""
