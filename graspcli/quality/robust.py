"""Robust quality: every metric under contact uncertainty, by seeded Monte Carlo.

Each sample perturbs every contact independently (Weisz & Allen 2012;
Dex-Net's robust ε, Mahler et al. 2016):

* friction: μ' = max(μ + σ_μ z, μ_floor), μ_torsion scaled by μ'/μ;
* position: p' = p + σ_p z (z ~ N(0, I) per axis) — re-projected onto the
  body's surface, with the surface's inward normal there, when the body is
  known (primitives and meshes: ``closest_points``);
* normal: tilted by the angle σ_n‖z_t‖ towards a Gaussian tangent
  direction z_t (each tangent component ~ N(0, σ_n²)).

All random numbers are drawn at once, in a fixed layout, from
``numpy.random.default_rng(seed)``: the same seed gives the same samples
whatever σ is zero, and whatever metrics are asked. Each sample is a full
wrench system; force closure is decided on its exact cones (certified), and
each base metric is evaluated on it by the same function as for the nominal
grasp. Statistics: mean, standard deviation, the pessimistic quantile (the
low q-quantile of a higher-is-better metric, the high (1 − q)-quantile of a
lower-is-better one), min, max, and the probability of force closure.
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from graspcli.contact.models import Contact
from graspcli.quality.context import QualityContext, RobustSettings
from graspcli.wrench.system import WrenchSystem

#: Perturbed friction coefficients are kept at least this large: a cone
#: needs μ > 0, and below 1e-3 a contact is frictionless in all but name.
MU_FLOOR = 1e-3


def _tilt(normal: np.ndarray, z: np.ndarray, sigma: float) -> np.ndarray:
    """Rotate a unit normal by the angle σ‖z_t‖ towards z_t (z's tangent part)."""
    zt = z - (z @ normal) * normal
    a = sigma * float(np.linalg.norm(zt))
    if a == 0.0:
        return normal
    return np.cos(a) * normal + np.sin(a) * zt / np.linalg.norm(zt)


def perturbed_systems(system: WrenchSystem, settings: RobustSettings, body=None) -> list[WrenchSystem]:
    """``settings.samples`` perturbed copies of ``system`` (same load and λ)."""
    rng = np.random.default_rng(settings.seed)
    S, k, d = int(settings.samples), system.k, 2 if system.planar else 3
    z_mu = rng.standard_normal((S, k))
    z_pos = rng.standard_normal((S, k, d))
    z_nrm = rng.standard_normal((S, k, d))
    reproject = settings.position_sigma > 0 and body is not None and hasattr(body, "closest_points")
    out = []
    for s in range(S):
        positions = np.array([c.position for c in system.contacts]) + settings.position_sigma * z_pos[s]
        normals = np.array([c.normal for c in system.contacts])
        if reproject:
            positions, outward = body.closest_points(positions)
            normals = -np.asarray(outward, dtype=float)
        contacts = []
        for i, c in enumerate(system.contacts):
            mu, mut = c.mu, c.mu_torsion
            if c.model.has_friction and settings.mu_sigma > 0:
                mu = max(c.mu + settings.mu_sigma * z_mu[s, i], MU_FLOOR)
                mut = c.mu_torsion * mu / c.mu
            n = _tilt(normals[i], z_nrm[s, i], settings.normal_sigma) if settings.normal_sigma > 0 else normals[i]
            contacts.append(Contact(positions[i], n, c.model, mu, mut, name=c.name))
        out.append(system.with_contacts(tuple(contacts)))
    return out


def sample_contexts(ctx: QualityContext) -> list[QualityContext]:
    """The perturbed grasps of ``ctx`` as quality contexts, drawn once per context."""
    if "robust_samples" not in ctx.cache:
        ctx.cache["robust_samples"] = [ctx.with_system(s) for s in perturbed_systems(ctx.system, ctx.robust, ctx.body)]
    return ctx.cache["robust_samples"]


def statistics(values: list[float | None], quantile: float, higher_is_better: bool) -> dict:
    """mean, std, pessimistic quantile, min, max and count of the defined values."""
    v = np.array([x for x in values if x is not None], dtype=float)
    if v.size == 0:
        return {"mean": None, "std": None, "quantile": None, "min": None, "max": None, "defined": 0}
    q = quantile if higher_is_better else 1.0 - quantile
    return {
        "mean": float(v.mean()),
        "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
        "quantile": float(np.quantile(v, q)),
        "min": float(v.min()),
        "max": float(v.max()),
        "defined": int(v.size),
    }


def robust_metric(
    ctx: QualityContext, name: str, metric: Callable[[QualityContext], "float | None"], higher_is_better: bool
) -> dict:
    """Statistics of the base metric ``name`` over the perturbed grasps (memoised in the context by name).

    ``metric`` evaluates it on one grasp's context and ``higher_is_better``
    gives its sense (both from the registry in :mod:`graspcli.quality`,
    which this module does not import).
    """
    memo = ctx.cache.setdefault("robust_stats", {})
    if name not in memo:
        values = []
        for sc in sample_contexts(ctx):
            v = metric(sc)
            values.append(None if v is None else float(v))
        memo[name] = statistics(values, ctx.robust.quantile, higher_is_better)
        _record(ctx)
    return memo[name]


def p_force_closure(ctx: QualityContext) -> float:
    """Fraction of perturbed grasps that are force closure on the exact cones [-]."""
    if "robust_p_fc" not in ctx.cache:
        ctx.cache["robust_p_fc"] = float(np.mean([sc.closure()[0] for sc in sample_contexts(ctx)]))
        _record(ctx)
    return ctx.cache["robust_p_fc"]


def _record(ctx: QualityContext) -> None:
    """Keep the report's ``robust`` evidence block up to date."""
    r = ctx.robust
    block = {
        "samples": int(r.samples),
        "seed": int(r.seed),
        "mu_sigma": r.mu_sigma,
        "position_sigma": r.position_sigma,
        "normal_sigma": r.normal_sigma,
        "quantile": r.quantile,
        "reprojected": bool(r.position_sigma > 0 and ctx.body is not None and hasattr(ctx.body, "closest_points")),
        "metrics": dict(sorted(ctx.cache.get("robust_stats", {}).items())),
    }
    if "robust_p_fc" in ctx.cache:
        block["p_force_closure"] = ctx.cache["robust_p_fc"]
    ctx.evidence()["robust"] = block
