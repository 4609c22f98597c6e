"""The wrench system: the one formulation grasps, legs and cables share."""
from graspcli.wrench.system import WrenchSystem

__all__ = ["WrenchSystem"]
