"""Algebraic measures of the λ-scaled grasp map (MLS §5.5; Roa & Suárez 2015)."""
from __future__ import annotations

import numpy as np

from graspcli.wrench.system import WrenchSystem


def _singular_values(system: WrenchSystem) -> np.ndarray:
    sv = np.linalg.svd(system.scaled_grasp_map, compute_uv=False)
    full = np.zeros(system.p)
    full[: sv.size] = sv
    return full


def min_singular(system: WrenchSystem) -> float:
    """σmin of the scaled grasp map [N per N]: the weakest wrench direction."""
    return float(_singular_values(system)[-1])


def isotropy(system: WrenchSystem) -> float:
    """σmin/σmax of the scaled grasp map ∈ [0, 1] [-]: 1 for a uniform grasp."""
    sv = _singular_values(system)
    return float(sv[-1] / sv[0]) if sv[0] > 0 else 0.0


def psi(system: WrenchSystem) -> float:
    """MLS §5.5 simplified measure ξᵀGᵀGξ = ‖Σ_i [n_i ; (p_i × n_i)/λ]‖² [-].

    ξ puts a unit normal force on every contact; ψ = 0 for a balanced grasp.
    """
    Gr = system.row_scale[:, None] * system.grasp_map
    s = Gr @ system.axis
    return float(s @ s)
