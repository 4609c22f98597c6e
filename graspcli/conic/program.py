"""Conic program records in the standard form shared by clarabel, SCS and ECOS:

.. math::  \\min_z \\tfrac12 z^T P z + q^T z \\quad\\text{s.t.}\\quad s = b - A z \\in K

with K a product of zero, non-negative, second-order and exponential cones
(in that vocabulary: ``zero``, ``nonneg``, ``soc``, ``exp``; the exponential
cone is clarabel's closure of {(x, y, z) : y > 0, y·exp(x/y) ≤ z}). Programs are built row block by
row block with :class:`ConicBuilder`; variables may be added at any time.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from graspcli.typed import FloatArray

CONE_KINDS = ("zero", "nonneg", "soc", "exp")


@dataclass(frozen=True)
class ConicProgram:
    """A conic program; dense arrays (the problems here have tens of variables).

    Attributes
    ----------
    P : (n, n) float, symmetric (zero for linear objectives)
    q : (n,) float
    A : (r, n) float
    b : (r,) float
    cones : tuple of (kind, dim), the row blocks of A in order
    """

    P: FloatArray
    q: FloatArray
    A: FloatArray
    b: FloatArray
    cones: tuple[tuple[str, int], ...]

    @property
    def n(self) -> int:
        return int(self.q.size)

    def slack(self, z: FloatArray) -> FloatArray:
        return self.b - self.A @ z

    def cone_violation(self, z: FloatArray) -> float:
        """Largest violation of ``b − A z ∈ K`` (0 when feasible)."""
        s = self.slack(z)
        worst, r = 0.0, 0
        for kind, d in self.cones:
            blk = s[r : r + d]
            if kind == "zero":
                worst = max(worst, float(np.max(np.abs(blk))) if d else 0.0)
            elif kind == "nonneg":
                worst = max(worst, float(np.max(-blk, initial=0.0)))
            elif kind == "exp":
                x, y, z = blk
                worst = max(worst, float(y * np.exp(x / y) - z) if y > 0 else float(max(x, -z, 0.0)))
            else:
                worst = max(worst, float(np.linalg.norm(blk[1:]) - blk[0]))
            r += d
        return worst


@dataclass(frozen=True)
class ConicSolution:
    """What a conic backend returns.

    ``status`` is one of ``solved``, ``infeasible`` (primal infeasible: ``z``
    holds a Farkas certificate Aᵀz = 0, bᵀz < 0, z ∈ K*), ``unbounded``,
    ``failed``. ``raw_status`` keeps the backend's own word.
    """

    status: str
    z: FloatArray | None  # primal variables
    y: FloatArray | None  # dual variables of the rows (clarabel's z)
    objective: float | None
    iterations: int
    raw_status: str
    message: str = ""


@dataclass
class ConicBuilder:
    """Accumulates variables and row blocks of a :class:`ConicProgram`."""

    n: int = 0
    _rows: list[tuple[FloatArray, FloatArray]] = field(default_factory=list)
    _cones: list[tuple[str, int]] = field(default_factory=list)

    def add_variables(self, count: int) -> int:
        """Append ``count`` variables; returns the index of the first."""
        start = self.n
        self.n += int(count)
        return start

    def add(self, kind: str, A: FloatArray, b: FloatArray) -> None:
        """Add ``b − A z ∈ K_kind``; A may have fewer columns than ``n`` (padded)."""
        if kind not in CONE_KINDS:
            raise ValueError(f"unknown cone kind {kind!r}")
        # the builders' own blocks are float arrays of the right rank already: no conversion to pay for
        if not (type(A) is np.ndarray and A.ndim == 2 and A.dtype == np.float64):
            A = np.atleast_2d(np.asarray(A, dtype=float))
        if not (type(b) is np.ndarray and b.ndim == 1 and b.dtype == np.float64):
            b = np.atleast_1d(np.asarray(b, dtype=float))
        if A.shape[0] != b.size:
            raise ValueError("A and b disagree on the number of rows")
        if kind == "exp" and b.size != 3:
            raise ValueError("an exponential cone has exactly 3 rows")
        if kind == "soc" and b.size < 2:
            raise ValueError("a second-order cone needs at least 2 rows")
        if A.shape[0] == 0:
            return
        self._rows.append((A, b))
        self._cones.append((kind, int(b.size)))

    def equal(self, A: FloatArray, b: FloatArray) -> None:
        """``A z = b``."""
        self.add("zero", A, b)

    def less_equal(self, A: FloatArray, b: FloatArray) -> None:
        """``A z ≤ b``."""
        self.add("nonneg", A, b)

    def in_soc(self, M: FloatArray, c: FloatArray) -> None:
        """``M z + c`` in the second-order cone {(t, u) : ‖u‖ ≤ t}."""
        self.add("soc", -np.asarray(M, dtype=float), np.asarray(c, dtype=float))

    def in_exp(self, M: FloatArray, c: FloatArray) -> None:
        """``M z + c`` (3 rows) in the exponential cone."""
        self.add("exp", -np.asarray(M, dtype=float), np.asarray(c, dtype=float))

    def nonneg(self, M: FloatArray, c: FloatArray) -> None:
        """``M z + c ≥ 0``."""
        self.add("nonneg", -np.asarray(M, dtype=float), np.asarray(c, dtype=float))

    def build(self, q: FloatArray | None = None, P: FloatArray | None = None) -> ConicProgram:
        n = self.n
        A = np.zeros((sum(d for _, d in self._cones), n))
        b = np.zeros(A.shape[0])
        r = 0
        for (Ai, bi) in self._rows:
            A[r : r + bi.size, : Ai.shape[1]] = Ai
            b[r : r + bi.size] = bi
            r += bi.size
        qq = np.zeros(n)
        if q is not None:
            q = np.asarray(q, dtype=float)
            qq[: q.size] = q
        PP = np.zeros((n, n))
        if P is not None:
            P = np.asarray(P, dtype=float)
            PP[: P.shape[0], : P.shape[1]] = P
        return ConicProgram(P=PP, q=qq, A=A, b=b, cones=tuple(self._cones))
