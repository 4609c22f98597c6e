"""Quality metrics over a stack of grasps (all grasps of a unit of work).

The stack-shaped entry point the pipeline calls. It gives the values of
:func:`graspcli.quality.evaluate`, grasp by grasp, each context keeping its
own evidence; the wrench-space and singular-value metrics are computed per
group of grasps of one shape from stacked arrays (see :func:`evaluate_stack`).
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graspcli.quality import (METRICS, algebraic, bracketed_epsilon_l1, declined_volume_l1, epsilon_linf_value,
                              wrench_space)
from graspcli.quality.context import QualityContext
from graspcli.typed import FloatArray


def _isotropy(sv: FloatArray) -> FloatArray:
    top = sv[:, 0]
    return np.where(top > 0, sv[:, -1] / np.where(top > 0, top, 1.0), 0.0)


#: Metrics that are functions of the scaled grasp map's singular values alone,
#: as functions of (n, p) singular values (largest first) → (n,) values: the
#: formulas of :mod:`graspcli.quality.algebraic`, row-wise.
SINGULAR_VALUE_METRICS = {
    "min_singular": lambda sv: sv[:, -1],
    "isotropy": _isotropy,
    "ellipsoid_volume": lambda sv: np.prod(sv, axis=1),
}


def candidate_score(name: str, model, mu: float, mu_torsion: float, edges: int):
    """``score(Gr, sv, keep=None) -> (n,)`` of metric ``name`` over a stack of spatial grasps of one model, or None.

    For the candidates of a sampler: Gr (n, p, m) are their torque-scaled
    grasp maps and sv (n, p) the singular values of their scaled maps. The
    singular-value metrics and ``epsilon_l1`` (the compiled search over the
    stacked primitive wrenches, :func:`graspcli.quality.wrench_space.epsilon_l1_stack`)
    have this form; any other metric gives None. With ``keep``, only the
    values that can rank among the best ``keep`` need be exact: ``epsilon_l1``
    then measures only those (:func:`graspcli.quality.wrench_space.epsilon_l1_top`)
    and gives NaN (ranked last) for the others; the singular-value metrics,
    which cost nothing more, give every value.
    """
    if name in SINGULAR_VALUE_METRICS:
        metric = SINGULAR_VALUE_METRICS[name]
        return lambda Gr, sv, keep=None: metric(sv)
    if name == "epsilon_l1":
        def epsilon(Gr, sv, keep=None):
            W = wrench_space.primitives_of_maps(Gr, model, mu, mu_torsion, edges)
            return wrench_space.epsilon_l1_stack(W) if keep is None else wrench_space.epsilon_l1_top(W, keep)

        return epsilon
    return None


def _shape(ctx: QualityContext) -> tuple:
    s = ctx.system
    return (s.planar, tuple(c.model for c in s.contacts), ctx.cone_edges)


def _wrench_space_values(name: str, contexts: list[QualityContext]) -> list[float | None]:
    """One wrench-space metric over contexts of one shape, from one stacked set of primitives."""
    blocks = wrench_space.stacked_contact_primitives([ctx.system for ctx in contexts], contexts[0].cone_edges)
    if name == "epsilon_l1":  # one compiled call over the group: per grasp the steps of epsilon_of_primitives
        W = np.concatenate(blocks, axis=1)
        eps, exact = wrench_space.epsilon_l1_stack_exact(W)
        for j in np.flatnonzero(~exact):  # ε is a bracket's lower end: say so (the kernel returns no upper end)
            bracketed_epsilon_l1(contexts[j], wrench_space.compiled_bracket(W[j]), W.shape[1])
        return [float(v) for v in eps]
    out = []
    for j in range(len(contexts)):
        mine = [b[j] for b in blocks]
        if name == "epsilon_linf":
            out.append(epsilon_linf_value(contexts[j], mine))
            continue
        W = np.vstack(mine)
        v = wrench_space.volume_of_primitives(W)
        if v is None:
            declined_volume_l1(contexts[j], W.shape[0])
        out.append(v)
    return out


def _singular_values(contexts: list[QualityContext]) -> FloatArray:
    """(n, p) singular values of the scaled grasp maps of contexts of one shape (one stacked SVD)."""
    s0 = contexts[0].system
    sv = np.linalg.svd(np.stack([ctx.system.scaled_grasp_map for ctx in contexts]), compute_uv=False)
    full = np.zeros((len(contexts), s0.p))
    full[:, : sv.shape[1]] = sv
    return algebraic.rank_cut(full)


def _algebraic_value(name: str, sv: FloatArray) -> float:
    """:mod:`graspcli.quality.algebraic`'s value of ``name`` from one grasp's singular values."""
    if name == "min_singular":
        return float(sv[-1])
    if name == "isotropy":
        return float(sv[-1] / sv[0]) if sv[0] > 0 else 0.0
    return float(np.prod(sv))


#: Metrics :func:`evaluate_stack` computes for a whole shape group at once.
WRENCH_SPACE_STACKED = frozenset({"epsilon_l1", "epsilon_linf", "volume_l1"})
ALGEBRAIC_STACKED = frozenset({"min_singular", "isotropy", "ellipsoid_volume"})


def evaluate_stack(names: Sequence[str], contexts: Sequence[QualityContext]) -> list[dict[str, float | None]]:
    """The named metrics of every grasp: one ``{name: value or None}`` per context, in input order.

    The values of :func:`graspcli.quality.evaluate`, context by context. The
    wrench-space metrics (ε, ε∞, the L1 volume) and the singular-value ones
    are computed per shape group (same contact models and cone edges) from
    one stacked set of primitive wrenches and one stacked SVD, entry for
    entry the arrays of the single path, and the compiled hull kernels; the
    rest metric by metric.

    Parameters
    ----------
    names : sequence of str
        Metric names (``analysis.quality``); an unknown one raises KeyError
        with the known list, as :func:`graspcli.quality.evaluate` does.
    contexts : sequence of QualityContext, length n
        One per grasp (its wrench system, closure verdict and options);
        metrics that leave evidence write it into their own context.

    Returns
    -------
    list of dict, length n
    """
    names = list(names)
    contexts = list(contexts)
    for name in names:
        if name not in METRICS:
            raise KeyError(f"unknown quality metric {name!r}; known: {', '.join(sorted(METRICS))}")
    stacked: dict[str, list[float | None]] = {}
    wanted_ws = [n for n in names if n in WRENCH_SPACE_STACKED]
    wanted_alg = [n for n in names if n in ALGEBRAIC_STACKED]
    if contexts and (wanted_ws or wanted_alg):
        groups: dict[tuple, list[int]] = {}
        for i, ctx in enumerate(contexts):
            groups.setdefault(_shape(ctx), []).append(i)
        for name in wanted_ws + wanted_alg:
            stacked[name] = [None] * len(contexts)
        for idx in groups.values():
            group = [contexts[i] for i in idx]
            for name in wanted_ws:
                for i, v in zip(idx, _wrench_space_values(name, group)):
                    stacked[name][i] = v
            if wanted_alg:
                sv = _singular_values(group)
                for name in wanted_alg:
                    for i, row in zip(idx, sv):
                        stacked[name][i] = _algebraic_value(name, row)
    out = []
    for i, ctx in enumerate(contexts):
        values: dict[str, float | None] = {}
        for name in names:
            if name in stacked:
                v = stacked[name][i]
            else:
                v = METRICS[name](ctx)
            values[name] = None if v is None else float(v)
        out.append(values)
    return out


__all__ = ["ALGEBRAIC_STACKED", "SINGULAR_VALUE_METRICS", "candidate_score", "WRENCH_SPACE_STACKED", "evaluate_stack"]
