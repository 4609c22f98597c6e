"""Cable-robot workspace maths over many poses at once: pure numpy, no I/O.

- :mod:`~graspcli.cables.structure` — structure matrices Aᵀ of a whole scan
  (poses stacked), the same columns as :func:`graspcli.wrench.cables.cable_system`.
- :mod:`~graspcli.cables.capacity` — the available wrench set (a zonotope),
  its facets by hyperplane shifting and the capacity margin of a required
  wrench set.
- :mod:`~graspcli.cables.interference` — cable–cable segment distances in
  closed form and cable–body collisions (python-fcl).
"""
from graspcli.cables.capacity import CapacityMargin, capacity_margin, zonotope_facets
from graspcli.cables.interference import cable_cable_clearance, segment_distances
from graspcli.cables.structure import structure_matrices

__all__ = ["CapacityMargin", "capacity_margin", "zonotope_facets", "cable_cable_clearance", "segment_distances",
           "structure_matrices"]
