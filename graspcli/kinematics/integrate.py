"""Velocity profiles and fixed-step Runge–Kutta integration over them.

A profile is a list of knots ``(t_k, u_k)``: the input (a relative velocity,
an object twist) is linear between knots (``linear``) or held at ``u_k`` on
``[t_k, t_{k+1})`` (``hold``). Each segment between knots is cut into equal
steps no longer than the step asked for, so steps land on every knot and the
input is smooth inside every step: an explicit Runge–Kutta method of order p
then has a global error O(h^p), which :func:`integrate` can estimate by
step doubling (Richardson: ``(y_h − y_{h/2})·2^p/(2^p − 1)`` is the error of
``y_h`` to leading order).

Methods (Butcher tableaux): ``euler`` (order 1), ``midpoint`` (2), ``heun3``
(3), ``rk4`` (classical, 4).
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from graspcli.tol import STEP_COUNT_ROUNDING
from graspcli.typed import ArrayLike, FloatArray, frozen

#: Largest number of steps one trajectory may take: a typo in ``step`` (1e-9 s)
#: would otherwise run for days.
MAX_STEPS = 200_000


@dataclass(frozen=True)
class Tableau:
    """An explicit Runge–Kutta method: ``a`` (s, s) strictly lower, weights ``b`` (s,), nodes ``c`` (s,)."""

    name: str
    order: int
    a: tuple[tuple[float, ...], ...]
    b: tuple[float, ...]
    c: tuple[float, ...]


METHODS: dict[str, Tableau] = {
    "euler": Tableau("euler", 1, ((),), (1.0,), (0.0,)),
    "midpoint": Tableau("midpoint", 2, ((), (0.5,)), (0.0, 1.0), (0.0, 0.5)),
    "heun3": Tableau("heun3", 3, ((), (1 / 3,), (0.0, 2 / 3)), (0.25, 0.0, 0.75), (0.0, 1 / 3, 2 / 3)),
    "rk4": Tableau("rk4", 4, ((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)), (1 / 6, 1 / 3, 1 / 3, 1 / 6), (0.0, 0.5, 0.5, 1.0)),
}

INTERPOLATIONS = ("linear", "hold")


@dataclass(frozen=True)
class Profile:
    """An input given at knots.

    Parameters
    ----------
    times : (K,) float
        Strictly increasing knot times [s].
    values : (K, d) float
        The input at each knot (units of the input).
    interpolation : str
        ``linear`` between knots, or ``hold`` (piecewise constant, the value
        of the segment's first knot).
    """

    times: FloatArray
    values: FloatArray
    interpolation: str = "linear"

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=float).reshape(-1)
        v = np.asarray(self.values, dtype=float)
        v = v.reshape(t.size, -1) if v.size else np.zeros((t.size, 0))
        if t.size < 1:
            raise ValueError("a profile needs at least one knot")
        if np.any(np.diff(t) <= 0):
            raise ValueError("knot times must be strictly increasing")
        if self.interpolation not in INTERPOLATIONS:
            raise ValueError(f"interpolation: expected one of {', '.join(INTERPOLATIONS)}, got {self.interpolation!r}")
        object.__setattr__(self, "times", frozen(t))
        object.__setattr__(self, "values", frozen(v))

    @property
    def start(self) -> float:
        return float(self.times[0])

    @property
    def end(self) -> float:
        return float(self.times[-1])

    @property
    def segments(self) -> int:
        return self.times.size - 1

    def on_segment(self, k: int, t: float) -> FloatArray:
        """The input at ``t`` on segment k (``[t_k, t_{k+1}]``, closed: hold keeps u_k at its end)."""
        if self.interpolation == "hold":
            return self.values[k]
        t0, t1 = self.times[k], self.times[k + 1]
        w = (t - t0) / (t1 - t0)
        return (1.0 - w) * self.values[k] + w * self.values[k + 1]

    def at(self, t: float) -> FloatArray:
        """The input at ``t`` (right-continuous at knots; the last value after the end)."""
        if self.segments == 0 or t >= self.end:
            return self.values[-1].copy()
        k = int(np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, self.segments - 1))
        return self.on_segment(k, t)


def step_counts(profile: Profile, step: float) -> list[int]:
    """Steps per segment: the fewest equal steps no longer than ``step`` [s]."""
    if not (np.isfinite(step) and step > 0):
        raise ValueError(f"step: expected a positive duration, got {step}")
    out = [max(1, math.ceil((t1 - t0) / step - STEP_COUNT_ROUNDING)) for t0, t1 in zip(profile.times[:-1], profile.times[1:])]
    if sum(out) > MAX_STEPS:
        raise ValueError(f"step {step:g} s over {profile.end - profile.start:g} s means {sum(out)} steps "
                         f"(at most {MAX_STEPS}); take a longer step")
    return out


class TrajectoryStop(Exception):
    """Raised by a rate or check function: the trajectory cannot go on (the message says why)."""


@dataclass(frozen=True)
class Integration:
    """States along a fixed-step integration.

    Attributes
    ----------
    times : (N,) float [s]
    states : (N, d) float
    method : str
    order : int
    steps : int
        Steps taken (N − 1).
    stopped : str or None
        Why the integration ended before the profile's end (None: it did not).
    """

    times: FloatArray
    states: FloatArray
    method: str
    order: int
    steps: int
    stopped: str | None = None


Rate = Callable[[float, FloatArray, FloatArray], FloatArray]


def integrate(rate: Rate, y0: ArrayLike, profile: Profile, step: float, method: str = "rk4", *,
              refine: int = 1, project: Callable[[FloatArray], FloatArray] | None = None,
              check: Callable[[float, FloatArray], None] | None = None) -> Integration:
    """Integrate ``ẏ = rate(t, y, u(t))`` from ``y0`` at the profile's start to its end.

    Parameters
    ----------
    rate : callable (t, y, u) -> ẏ
        May raise :class:`TrajectoryStop`: the states so far are returned
        with the reason.
    step : float
        Longest step [s]; ``refine`` divides every step (2 for step doubling).
    project : callable y -> y, optional
        Applied after every step (e.g. back onto SO(3)); it must not change
        a state by more than the step's local error.
    check : callable (t, y), optional
        Called at every grid point; may raise :class:`TrajectoryStop`.
    """
    tab = METHODS[method]
    y = np.array(y0, dtype=float)
    times, states = [profile.start], [y.copy()]
    stopped = None
    try:
        if check is not None:
            check(profile.start, y)
        for k, n in enumerate(step_counts(profile, step) if profile.segments else []):
            t0, t1 = float(profile.times[k]), float(profile.times[k + 1])
            n *= refine
            h = (t1 - t0) / n
            for j in range(n):
                t = t0 + j * h
                y = _rk_step(rate, tab, t, y, h, lambda s, k=k: profile.on_segment(k, s))
                if project is not None:
                    y = project(y)
                t_next = t1 if j == n - 1 else t0 + (j + 1) * h
                if check is not None:
                    check(t_next, y)
                times.append(t_next)
                states.append(y.copy())
    except TrajectoryStop as exc:
        stopped = str(exc)
    return Integration(frozen(times), frozen(np.array(states)), tab.name, tab.order, len(times) - 1, stopped)


def _rk_step(rate: Rate, tab: Tableau, t: float, y: FloatArray, h: float, u: Callable[[float], FloatArray]) -> FloatArray:
    ks: list[FloatArray] = []
    for i, ci in enumerate(tab.c):
        yi = y + h * sum((aij * kj for aij, kj in zip(tab.a[i], ks)), np.zeros_like(y))
        ti = t + ci * h
        ks.append(np.asarray(rate(ti, yi, u(ti)), dtype=float))
    return y + h * sum((bi * ki for bi, ki in zip(tab.b, ks)), np.zeros_like(y))


def richardson_error(coarse: Integration, fine: Integration) -> FloatArray | None:
    """Leading-order error (N, d) of ``coarse`` from a run ``fine`` with every step halved.

    ``(y_h − y_{h/2})·2^p/(2^p − 1)`` at the coarse grid points both runs
    reached; None when the fine run stopped earlier than the coarse one.
    """
    n = coarse.times.size
    if fine.times.size < 2 * n - 1:
        return None
    f = fine.states[::2][:n]
    scale = 2.0**coarse.order / (2.0**coarse.order - 1.0)
    return (coarse.states - f) * scale
