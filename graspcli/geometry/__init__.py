"""Bodies and their geometry: primitives (closed form) and meshes (trimesh)."""
from graspcli.geometry.body import Body
from graspcli.geometry.primitives import Box, Cylinder, Ellipsoid, Sphere

__all__ = ["Body", "Box", "Sphere", "Cylinder", "Ellipsoid"]
