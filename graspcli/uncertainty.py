"""The uncertainty model of the robust quality metrics: a core record that the spec layer fills.

It lives in a leaf module of its own, outside :mod:`graspcli.quality` (whose
package import loads the metrics) and outside :mod:`graspcli.spec` (which the
numerical core does not import), so that validating a spec loads none of the
core and the core imports nothing of the spec layer.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class RobustSettings:
    """Uncertainty model of the robust metrics (seeded Monte Carlo).

    Attributes
    ----------
    samples : int
        Perturbed grasps drawn.
    mu_sigma : float
        Standard deviation of each contact's μ (Gaussian, absolute) [-];
        μ_torsion follows in proportion.
    position_sigma : float
        Standard deviation of each contact position, per axis [m]; the
        perturbed point is re-projected onto the body's surface (and takes
        its normal there) when the body is known.
    normal_sigma : float
        Standard deviation of the normal's tilt, per tangent axis [rad].
    quantile : float
        The low (pessimistic) quantile reported, in (0, 0.5].
    seed : int
        Seed of the sampler: the same seed gives the same samples.
    """

    samples: int = 100
    mu_sigma: float = 0.0
    position_sigma: float = 0.0
    normal_sigma: float = 0.0
    quantile: float = 0.05
    seed: int = 0

    def __post_init__(self) -> None:
        if int(self.samples) < 1:
            raise ValueError(f"samples: expected a positive count, got {self.samples}")
        for name in ("mu_sigma", "position_sigma", "normal_sigma"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name}: expected a non-negative number, got {v}")
        if not 0.0 < float(self.quantile) <= 0.5:
            raise ValueError(f"quantile: expected a number in (0, 0.5], got {self.quantile}")


__all__ = ["RobustSettings"]
