"""Grasp synthesis by optimisation (MLS §5.5): move contacts along the surface to minimise ψ."""
from graspcli.synthesis.descent import SynthesisResult, SynthesisStep, synthesize_on_chart, synthesize_on_mesh
from graspcli.synthesis.psi import psi_and_gradient

__all__ = ["SynthesisResult", "SynthesisStep", "psi_and_gradient", "synthesize_on_chart", "synthesize_on_mesh"]
