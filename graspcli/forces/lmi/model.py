"""The LMI P(x) of a force program as Lorentz blocks and scalar rows (MLS §5.2, §5.6).

Every 2×2 block of MLS §5.2 is ``P_i = u·I + s1·σz + s2·σx + s3·σy`` with
``z_i = (u, s1, s2, s3)``: for a point contact ``(fn, ft1/μ, ft2/μ, 0)``, for
a soft contact ``(fn, ft1/μ, ft2/μ, mn/μt)`` (σy = [[0, −j], [j, 0]] carries
the Hermitian torsion term), for a planar point contact ``(fn, ft/μ, 0, 0)``.
Its eigenvalues are ``u ± ‖s‖``, so

.. math:: \\operatorname{tr} P_i = 2u,\\qquad \\det P_i = q(z_i) = u^2 - \\lVert s\\rVert^2,
          \\qquad \\operatorname{tr}(W P_i^{-1}) = \\frac{(Jw)\\cdot z_i}{q(z_i)}

with J = diag(1, −1, −1, −1) and, for a real symmetric weight block
``W = [[a, b], [b, c]]``, ``tr(W P_i) = w·z_i`` where ``w = (a + c, a − c, 2b, 0)``.
These are the trace and log det of the 2×2 Hermitian block itself; the real
4×4 embedding of a soft block doubles both (CONTRACT §4), so nothing here
uses it. A real weight never couples to the torsion term (tr(W σy) = 0).

Scalar 1×1 blocks ("rows") are slacks ``s_j = b_j − a_j·x ≥ 0``: a
frictionless contact's fn, a bound fn ≤ fn_max or fn ≥ fn_min, and every
linear limit ``ineq_A x ≤ ineq_b`` (DEXMART's joint-torque slacks τ − τ_lo
and τ_hi − τ).

Banded rows (dynamic torque-constraint selection). A row with a finite band δ
enters the barrier only while its slack is below δ, through the barrier minus
its second-order Taylor expansion at δ:

.. math:: ψ_δ(s) = f(s) - f(δ) - f'(δ)(s-δ) - \\tfrac12 f''(δ)(s-δ)^2 \\;(s < δ),
          \\qquad ψ_δ(s) = 0 \\;(s ≥ δ)

with f = 1/s (barrier) or −log s (analytic centre). ψ_δ is convex and C²
(f'' is decreasing) and exactly zero beyond δ, so rows far from their limits
can be left out of every evaluation without changing the optimum.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import chain, repeat
from operator import attrgetter, is_

import numpy as np

from graspcli.contact.blocks import LORENTZ_J, lmi_block_size, lorentz_map, lorentz_maps
from graspcli.typed import FloatArray, frozen

def p_sizes(contacts) -> tuple[int, ...]:
    """Rows of each contact's block of P: 1 (frictionless) or 2."""
    return tuple(lmi_block_size(c) for c in contacts)


def block_weight(W: FloatArray) -> FloatArray:
    """z-space weight (4,) of a symmetric (2, 2) or (1, 1) weight block: tr(W P) = w·z."""
    if W.shape == (1, 1):
        return np.array([W[0, 0], 0.0, 0.0, 0.0])
    a, b, c = W[0, 0], W[0, 1], W[1, 1]
    return np.array([a + c, a - c, 2.0 * b, 0.0])


@dataclass(frozen=True)
class LmiModel:
    """P(x) of one force program, in contact coordinates x.

    Attributes
    ----------
    TL : (nl, 4, m) float
        z_b = TL[b] x for every 2×2 block.
    AR : (nr, m) float
    BR : (nr,) float
        Row slacks s = BR − AR x (frictionless fn, bounds, linear limits).
    WL : (nl, 4), WR : (nr,) float
        Linear (trace) weights: tr(C P) or tr(Wp P) = Σ WL·z + Σ WR·s.
    LL : (nl, 4), LR : (nr,) float
        Inverse-barrier weights: tr(Wb P⁻¹) = Σ LL·z/q + Σ LR/s.
    band : (nr,) float
        Activation band δ of each row (inf: always active).
    limit_row : (nr,) bool
        Rows that are bounds or linear limits (not a frictionless contact).
    labels : tuple of str
        One name per row.
    """

    TL: FloatArray
    AR: FloatArray
    BR: FloatArray
    WL: FloatArray
    WR: FloatArray
    LL: FloatArray
    LR: FloatArray
    band: FloatArray
    limit_row: np.ndarray
    labels: tuple[str, ...]

    @property
    def nu(self) -> float:
        """Barrier parameter of −log det P: 2 per 2×2 block, 1 per row."""
        return 2.0 * self.TL.shape[0] + self.AR.shape[0]

    def blocks(self, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(z (nl, 4), s (nr,)) at x."""
        x = np.asarray(x, dtype=float)
        return self.TL @ x, self.BR - self.AR @ x

    def min_eigenvalue(self, x: FloatArray) -> float:
        """λmin(P(x)) [N or the row's unit]: > 0 iff x is strictly admissible."""
        z, s = self.blocks(x)
        lam = [z[:, 0] - np.linalg.norm(z[:, 1:], axis=1), s]
        return float(np.min(np.concatenate(lam), initial=np.inf))


def weight_blocks(W: FloatArray | None, sizes: tuple[int, ...]) -> list[FloatArray]:
    """The diagonal blocks of a weight matrix over P's rows (identity when None)."""
    out, r = [], 0
    for d in sizes:
        out.append(np.eye(d) if W is None else np.asarray(W[r : r + d, r : r + d], dtype=float))
        r += d
    return out


def band_value(s: float, delta: float, kind: str) -> float:
    """ψ_δ(s) of the module docstring; kind ``log`` (−log s) or ``inv`` (1/s)."""
    if s >= delta:
        return 0.0
    if not np.isfinite(delta):
        return -np.log(s) if kind == "log" else 1.0 / s
    if kind == "log":
        return -np.log(s) + np.log(delta) + (s - delta) / delta - (s - delta) ** 2 / (2 * delta**2)
    return 1.0 / s - 3.0 / delta + 3.0 * s / delta**2 - s**2 / delta**3


def build_lmi_model(program) -> LmiModel:
    """The LMI model of a :class:`~graspcli.forces.program.ForceProgram`.

    The weights are C (analytic_center) or Wp and Wb (barrier); other
    objectives get zero weights. Rows of linear limits take their weights
    from the trailing diagonal of the weight matrices and their bands from
    ``program.ineq_band``; bound rows have weight 1 and no band.

    Raises
    ------
    ValueError
        For contact-force norm bounds (a hand's ``max_force``): ‖f_i‖ ≤ F_i
        is an affine Lorentz block with a constant term, which this model
        (linear blocks, scalar rows) does not carry; such programs are
        reported ``failed`` with this message rather than solved without it.
    """
    if getattr(program, "force_max", None) is not None and np.any(np.isfinite(program.force_max)):
        raise ValueError("contact-force norm bounds (a hand's max_force) are not supported by the LMI objectives; "
                         "joint-torque limits are (use min_normal_sum, min_max_normal or min_norm for force bounds)")
    sysm = program.system
    m = sysm.m
    sizes = p_sizes(sysm.contacts)
    r_ineq = 0 if program.ineq_A is None else program.ineq_A.shape[0]
    all_sizes = sizes + (1,) * r_ineq
    if program.objective == "analytic_center":
        lin, inv = weight_blocks(program.C, all_sizes), None
    elif program.objective == "barrier":
        lin, inv = weight_blocks(program.Wp, all_sizes), weight_blocks(program.Wb, all_sizes)
    else:
        lin = inv = None
    TL, WL, LL = [], [], []
    AR, BR, WR, LR, band, lim, labels = [], [], [], [], [], [], []

    def row(a, b, w, lw, delta, is_limit, label):
        AR.append(a)
        BR.append(b)
        WR.append(w)
        LR.append(lw)
        band.append(delta)
        lim.append(is_limit)
        labels.append(label)

    for i, (c, o) in enumerate(zip(sysm.contacts, sysm.offsets)):
        T = lorentz_map(c)
        w = block_weight(lin[i]) if lin is not None else np.zeros(4)
        lw = (LORENTZ_J @ block_weight(inv[i])) if inv is not None else np.zeros(4)
        if T is None:
            a = np.zeros(m)
            a[o + c.normal_index] = -1.0
            row(a, 0.0, w[0], lw[0], np.inf, False, f"contact{i}.fn >= 0")
            continue
        Tm = np.zeros((4, m))
        Tm[:, o : o + c.dim] = T
        TL.append(Tm)
        WL.append(w)
        LL.append(lw)
    idx = sysm.normal_indices
    for i in range(sysm.k):
        if np.isfinite(program.fn_max[i]):
            a = np.zeros(m)
            a[idx[i]] = 1.0
            row(a, program.fn_max[i], 1.0 if lin is not None else 0.0, 1.0 if inv is not None else 0.0, np.inf, True,
                f"contact{i}.fn <= {program.fn_max[i]:g}")
        if program.fn_min[i] > 0:
            a = np.zeros(m)
            a[idx[i]] = -1.0
            row(a, -program.fn_min[i], 1.0 if lin is not None else 0.0, 1.0 if inv is not None else 0.0, np.inf, True,
                f"contact{i}.fn >= {program.fn_min[i]:g}")
    k0 = len(sizes)
    bands = program.ineq_band if program.ineq_band is not None else np.full(r_ineq, np.inf)
    for j in range(r_ineq):
        delta = float(bands[j])
        w = float(lin[k0 + j][0, 0]) if lin is not None else 0.0
        lw = float(inv[k0 + j][0, 0]) if inv is not None else 0.0
        if np.isfinite(delta):
            w = 0.0  # a banded row contributes only ψ_δ (zero far from the limit)
        label = program.ineq_labels[j] if j < len(program.ineq_labels) else f"limit{j}"
        row(program.ineq_A[j], float(program.ineq_b[j]), w, lw, delta, True, label)
    nl, nr = len(TL), len(AR)
    return LmiModel(
        TL=frozen(np.array(TL).reshape(nl, 4, m)),
        AR=frozen(np.array(AR).reshape(nr, m)),
        BR=frozen(np.array(BR, dtype=float)),
        WL=frozen(np.array(WL).reshape(nl, 4)),
        WR=frozen(np.array(WR, dtype=float)),
        LL=frozen(np.array(LL).reshape(nl, 4)),
        LR=frozen(np.array(LR, dtype=float)),
        band=frozen(np.array(band, dtype=float)),
        limit_row=frozen(np.array(lim, dtype=bool), dtype=bool),
        labels=tuple(labels),
    )


def lmi_objective(model: LmiModel, x: FloatArray, kind: str) -> float:
    """tr(C P) − log det P (``log``) or tr(Wp P + Wb P⁻¹) (``inv``) at x; inf outside P ≻ 0."""
    z, s = model.blocks(x)
    q = z[:, 0] ** 2 - np.sum(z[:, 1:] ** 2, axis=1)
    if np.any(z[:, 0] <= 0) or np.any(q <= 0) or np.any(s <= 0):
        return float("inf")
    total = float(np.sum(model.WL * z) + model.WR @ s)
    if kind == "log":
        total -= float(np.sum(np.log(q)))
        total += sum(band_value(sj, dj, "log") for sj, dj in zip(s, model.band))
    else:
        total += float(np.sum(np.sum(model.LL * z, axis=1) / q))
        total += sum(lr * band_value(sj, dj, "inv") for sj, dj, lr in zip(s, model.band, model.LR))
    return total


def lmi_matrix(model: LmiModel, x: FloatArray) -> FloatArray:
    """The real symmetric embedding of P(x): each 2×2 Hermitian block as its 4×4 real form
    [[Re, −Im], [Im, Re]] (spectrum doubled), rows as 1×1 blocks. For checks and tests."""
    z, s = model.blocks(x)
    blocks = []
    for u, s1, s2, s3 in z:
        re = np.array([[u + s1, s2], [s2, u - s1]])
        im = np.array([[0.0, -s3], [s3, 0.0]])
        blocks.append(np.block([[re, -im], [im, re]]))
    blocks.extend(np.array([[v]]) for v in s)
    n = sum(b.shape[0] for b in blocks)
    P = np.zeros((n, n))
    r = 0
    for b in blocks:
        d = b.shape[0]
        P[r : r + d, r : r + d] = b
        r += d
    return P


def _stacked_weight(programs, name: str, n: int) -> FloatArray:
    """(B, p̄, p̄) weight ``name`` of every program (identity where it is None)."""
    Ws = [getattr(p, name) for p in programs]
    if all(W is None for W in Ws):
        return np.broadcast_to(np.eye(n), (len(programs), n, n))
    return np.array([np.eye(n) if W is None else np.asarray(W, dtype=float) for W in Ws])


def _block_weights(W: FloatArray, r: int, d: int) -> FloatArray:
    """(B, 4) z-space weights of :func:`block_weight` of the diagonal blocks W[:, r:r+d, r:r+d]."""
    out = np.zeros((W.shape[0], 4))
    if d == 1:
        out[:, 0] = W[:, r, r]
        return out
    a, b, c = W[:, r, r], W[:, r, r + 1], W[:, r + 1, r + 1]
    out[:, 0], out[:, 1], out[:, 2] = a + c, a - c, 2.0 * b
    return out


def stack_lmi_models(programs, bounds: tuple[FloatArray, FloatArray] | None = None) -> tuple[dict[str, FloatArray], FloatArray, float]:
    """The arrays of :func:`build_lmi_model` for programs of one shape, stacked on a leading axis B.

    Returns (arrays, limit_row, nu): ``arrays`` holds TL (B, nl, 4, m),
    AR (B, nr, m), BR, WL, WR, LL, LR and band, equal entry for entry to
    ``np.stack`` of the programs' models (and the programs' fn_min, fn_max (B, k)), but built with one vectorised step
    per contact slot and row instead of one model per program. The programs
    must share contact models, planarity, finite ``fn_max`` entries,
    positive ``fn_min`` entries and the number of limit rows
    (:func:`graspcli.forces.lmi.reduction.shape_key`). ``bounds``, when given,
    is the programs' (fn_min, fn_max) already stacked, (B, k) each (see
    :func:`graspcli.forces.lmi.reduction.shape_groups`).

    Raises
    ------
    ValueError
        As :func:`build_lmi_model`.
    """
    p0 = programs[0]
    if not all(map(is_, map(attrgetter("force_max"), programs), repeat(None))):
        for p in programs:
            if p.force_max is not None and np.any(np.isfinite(p.force_max)):
                build_lmi_model(p)  # raises its message
    sysm = p0.system
    B, m, k = len(programs), sysm.m, sysm.k
    sizes = p_sizes(sysm.contacts)
    r_ineq = 0 if p0.ineq_A is None else p0.ineq_A.shape[0]
    n_rows = sum(sizes) + r_ineq
    lin = inv = None
    if p0.objective == "analytic_center":
        lin = _stacked_weight(programs, "C", n_rows)
    elif p0.objective == "barrier":
        lin, inv = _stacked_weight(programs, "Wp", n_rows), _stacked_weight(programs, "Wb", n_rows)
    zeros = np.zeros((B, 4))
    TL, WL, LL = [], [], []
    AR, BR, WR, LR, band, lim = [], [], [], [], [], []

    def row(a, b, w, lw, delta, is_limit):
        AR.append(np.broadcast_to(a, (B, m)))
        BR.append(np.broadcast_to(b, (B,)))
        WR.append(np.broadcast_to(w, (B,)))
        LR.append(np.broadcast_to(lw, (B,)))
        band.append(np.broadcast_to(delta, (B,)))
        lim.append(is_limit)

    J = np.diag(LORENTZ_J) if inv is not None else None
    # every program has the k contacts of the shape: slot i of the flattened contacts is flat[i::k]
    flat = list(chain.from_iterable(map(attrgetter("system.contacts"), programs)))
    T_all = None
    if k > 1 and len(set(map(attrgetter("model"), sysm.contacts))) == 1 and lmi_block_size(sysm.contacts[0]) == 2:
        # one model (and dimension) in every slot: every contact's map in one call, the same arithmetic per contact
        T_all = lorentz_maps(flat).reshape(B, k, 4, -1)
    r0 = 0
    for i, (c, o) in enumerate(zip(sysm.contacts, sysm.offsets)):
        T = T_all[:, i] if T_all is not None else lorentz_maps(flat[i::k])
        w = _block_weights(lin, r0, sizes[i]) if lin is not None else zeros
        lw = J * _block_weights(inv, r0, sizes[i]) if inv is not None else zeros
        r0 += sizes[i]
        if T is None:
            a = np.zeros(m)
            a[o + c.normal_index] = -1.0
            row(a, 0.0, w[:, 0], lw[:, 0], np.inf, False)
            continue
        TL.append((o, c.dim, T))  # placed into TL (B, nl, 4, m) below, without a (B, 4, m) temporary per block
        WL.append(w)
        LL.append(lw)
    idx = sysm.normal_indices
    if bounds is None:
        bounds = (np.array(list(map(attrgetter("fn_min"), programs)), dtype=float),
                  np.array(list(map(attrgetter("fn_max"), programs)), dtype=float))
    fn_min, fn_max = (np.asarray(a, dtype=float).reshape(B, k) for a in bounds)
    on = 1.0 if lin is not None else 0.0
    on_inv = 1.0 if inv is not None else 0.0
    # which bounds are rows (the shape's pattern), as plain bools: one test for all contacts, not two a contact
    upper, lower = np.isfinite(p0.fn_max).tolist(), (p0.fn_min > 0).tolist()
    for i in range(k):
        if upper[i]:
            a = np.zeros(m)
            a[idx[i]] = 1.0
            row(a, fn_max[:, i], on, on_inv, np.inf, True)
        if lower[i]:
            a = np.zeros(m)
            a[idx[i]] = -1.0
            row(a, -fn_min[:, i], on, on_inv, np.inf, True)
    if r_ineq:
        A = np.array([p.ineq_A for p in programs])
        b = np.array([p.ineq_b for p in programs])
        bands = np.array([np.full(r_ineq, np.inf) if p.ineq_band is None else p.ineq_band for p in programs], dtype=float)
        for j in range(r_ineq):
            rr = sum(sizes) + j
            w = lin[:, rr, rr] if lin is not None else 0.0
            lw = inv[:, rr, rr] if inv is not None else 0.0
            # a banded row contributes only ψ_δ (zero far from the limit)
            row(A[:, j], b[:, j], np.where(np.isfinite(bands[:, j]), 0.0, w), lw, bands[:, j], True)
    nl, nr = len(TL), len(AR)

    def stack(parts, shape, axis=1):
        return np.ascontiguousarray(np.stack(parts, axis=axis), dtype=float) if parts else np.zeros(shape)

    TLa = np.zeros((B, nl, 4, m))
    if T_all is not None:  # block b's map at columns b·d … b·d + d − 1, every block in one assignment
        blocks = np.arange(nl)
        TLa.reshape(B, nl, 4, nl, T_all.shape[3])[:, blocks, :, blocks, :] = T_all.transpose(1, 0, 2, 3)
    else:
        for b, (o, d, T) in enumerate(TL):
            TLa[:, b, :, o : o + d] = T
    arrays = {
        "TL": TLa,
        "AR": stack(AR, (B, 0, m)),
        "BR": stack(BR, (B, 0)),
        # zero weights (the SOCP objectives) are zeros of the stacked shape, without stacking per block
        "WL": stack(WL, (B, 0, 4)) if lin is not None else np.zeros((B, nl, 4)),
        "WR": stack(WR, (B, 0)),
        "LL": stack(LL, (B, 0, 4)) if inv is not None else np.zeros((B, nl, 4)),
        "LR": stack(LR, (B, 0)),
        "band": stack(band, (B, 0)),
        "fn_min": fn_min,
        "fn_max": fn_max,
    }
    return arrays, np.array(lim, dtype=bool), 2.0 * nl + nr


def band_values(s: FloatArray, delta: FloatArray, kind: str) -> FloatArray:
    """:func:`band_value` elementwise over arrays of slacks and bands."""
    with np.errstate(divide="ignore", invalid="ignore"):
        plain = -np.log(s) if kind == "log" else 1.0 / s
        d = s - delta
        if kind == "log":
            taylor = plain + np.log(delta) + d / delta - d**2 / (2 * delta**2)
        else:
            taylor = plain - 3.0 / delta + 3.0 * s / delta**2 - s**2 / delta**3
    return np.where(s >= delta, 0.0, np.where(np.isfinite(delta), taylor, plain))


def lmi_objectives(arrays: dict[str, FloatArray], Z: FloatArray, S: FloatArray, kind: str) -> FloatArray:
    """:func:`lmi_objective` of a stack (arrays of :func:`stack_lmi_models`) at its blocks Z (B, nl, 4) and rows S (B, nr)."""
    q = Z[:, :, 0] ** 2 - np.sum(Z[:, :, 1:] ** 2, axis=2)
    outside = np.any(Z[:, :, 0] <= 0, axis=1) | np.any(q <= 0, axis=1) | np.any(S <= 0, axis=1)
    total = np.sum(arrays["WL"] * Z, axis=(1, 2)) + np.einsum("br,br->b", arrays["WR"], S)
    with np.errstate(divide="ignore", invalid="ignore"):
        if kind == "log":
            total = total - np.sum(np.log(q), axis=1) + np.sum(band_values(S, arrays["band"], "log"), axis=1)
        else:
            total = (total + np.sum(np.sum(arrays["LL"] * Z, axis=2) / q, axis=1)
                     + np.sum(arrays["LR"] * band_values(S, arrays["band"], "inv"), axis=1))
    return np.where(outside, np.inf, total)
