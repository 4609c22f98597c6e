"""Contact sampling on object surfaces: samplers, fingertip collision, candidate pipeline.

``select_grasps`` (in :mod:`graspcli.sampling.pipeline`) is the entry point:
surface → candidates (``surface`` or ``antipodal``) → collision-free with
python-fcl → force closure → ranked by a quality metric → the best kept.
"""
from graspcli.sampling.pipeline import ContactSpec, SamplingRequest, Selection, select_grasps
from graspcli.sampling.samplers import METHODS, CandidateSet, antipodal_candidates, antipodal_test, surface_candidates
from graspcli.sampling.surfaces import SamplingSurface, sampling_surface

__all__ = [
    "METHODS",
    "CandidateSet",
    "ContactSpec",
    "SamplingRequest",
    "SamplingSurface",
    "Selection",
    "antipodal_candidates",
    "antipodal_test",
    "sampling_surface",
    "select_grasps",
    "surface_candidates",
]
