"""Minimise ψ over the contacts' surface coordinates: projected steepest descent.

On a chart (sphere, ellipsoid, cylinder, torus, plane) each contact moves in
its coordinates α_i along the steepest-descent direction of the surface's own
metric, ``−(MᵀM)⁻¹ ∂ψ/∂α_i`` (so a step is a displacement on the surface, not
in the parameters: this keeps steps even near an ellipsoid's poles, where
``‖c_v‖ → 0``), and is projected back into the chart's domain. On a mesh each
contact moves in its tangent plane (M = I there) and is projected onto the
nearest surface point; normals are the smoothed (vertex-interpolated) ones so
that ψ varies continuously. Step lengths come from Armijo backtracking on the
true ψ after projection, so every accepted step lowers ψ.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from graspcli.geometry.surface import ParametricSurface, mesh_surface_geometry
from graspcli.synthesis.psi import psi_and_gradient
from graspcli.tol import SYNTHESIS_ARMIJO_C, SYNTHESIS_BOUND_MARGIN, SYNTHESIS_MIN_MOVE_RATIO, SYNTHESIS_PSI_TOL
from graspcli.typed import ArrayLike, FloatArray, frozen

#: Largest move of any contact in one step, relative to the torque length λ.
MAX_MOVE_RATIO = 0.1


@dataclass(frozen=True)
class SynthesisStep:
    """One accepted iterate (iteration 0 is the start).

    Attributes
    ----------
    iteration : int
    psi : float
    move : float
        Largest contact displacement of the step that led here [m] (0 at the start).
    points : (k, 3) float
        Contact positions [m].
    coordinates : (k, 2) float or None
        Chart coordinates α (None on meshes).
    """

    iteration: int
    psi: float
    move: float
    points: FloatArray
    coordinates: FloatArray | None = None


@dataclass(frozen=True)
class SynthesisResult:
    """The descent path and where it ended.

    ``reason`` is ``converged`` (ψ ≤ tolerance), ``stationary`` (zero
    gradient), ``stalled`` (no step lowers ψ) or ``max_iterations``.
    """

    path: tuple[SynthesisStep, ...]
    normals: FloatArray
    reason: str

    @property
    def final(self) -> SynthesisStep:
        return self.path[-1]

    @property
    def start(self) -> SynthesisStep:
        return self.path[0]


@dataclass(frozen=True)
class _Evaluation:
    psi: float
    direction: FloatArray  # descent direction in the state's coordinates
    slope: float  # dψ/dt at t = 0 along the direction (≤ 0)
    speed: float  # largest contact displacement per unit t [m]
    points: FloatArray
    normals: FloatArray


def _descend(
    evaluate: Callable[[Any], _Evaluation],
    retract: Callable[[Any, _Evaluation, float], Any],
    coordinates: Callable[[Any], FloatArray | None],
    state: Any,
    *,
    length: float,
    max_iterations: int,
    tolerance: float,
) -> SynthesisResult:
    ev = evaluate(state)
    path = [SynthesisStep(0, ev.psi, 0.0, frozen(ev.points), _frozen_or_none(coordinates(state)))]
    max_move, min_move = MAX_MOVE_RATIO * length, SYNTHESIS_MIN_MOVE_RATIO * length
    t = max_move / ev.speed if ev.speed > 0 else 0.0
    reason = "max_iterations"
    for it in range(1, max_iterations + 1):
        if ev.psi <= tolerance:
            reason = "converged"
            break
        if ev.speed <= 0 or ev.slope >= 0:
            reason = "stationary"
            break
        t = min(2.0 * t, max_move / ev.speed)
        while True:
            cand = retract(state, ev, t)
            ev2 = evaluate(cand)
            if ev2.psi < ev.psi and ev2.psi <= ev.psi + SYNTHESIS_ARMIJO_C * t * ev.slope:
                break
            t *= 0.5
            if t * ev.speed < min_move:
                cand = None
                break
        if cand is None:
            reason = "stalled"
            break
        move = float(np.max(np.linalg.norm(ev2.points - ev.points, axis=1)))
        state, ev = cand, ev2
        path.append(SynthesisStep(it, ev.psi, move, frozen(ev.points), _frozen_or_none(coordinates(state))))
    else:
        if ev.psi <= tolerance:
            reason = "converged"
    return SynthesisResult(tuple(path), frozen(ev.normals), reason)


def _frozen_or_none(a: FloatArray | None) -> FloatArray | None:
    return None if a is None else frozen(a)


def _bounded_project(chart: ParametricSurface, uv: FloatArray) -> FloatArray:
    out = chart.project(uv)
    for j in range(2):
        lo, hi = chart.lower[j], chart.upper[j]
        if not chart.periodic[j] and np.isfinite(lo) and np.isfinite(hi):
            pad = SYNTHESIS_BOUND_MARGIN * (hi - lo)
            out[:, j] = np.clip(out[:, j], lo + pad, hi - pad)
    return out


def synthesize_on_chart(
    chart: ParametricSurface,
    start: ArrayLike,
    reference: ArrayLike,
    torque_length: float,
    *,
    max_iterations: int = 200,
    tolerance: float = SYNTHESIS_PSI_TOL,
) -> SynthesisResult:
    """Minimise ψ over the chart coordinates (k, 2) of k contacts, from ``start``.

    Parameters
    ----------
    chart : ParametricSurface
    start : (k, 2) float
        Initial α_i (projected into the chart's domain).
    reference : (3,) float
        Torque reference point [m].
    torque_length : float
        λ [m].
    """
    c0 = np.asarray(reference, dtype=float)

    def evaluate(uv: FloatArray) -> _Evaluation:
        g = chart.geometry(uv)
        psi, grad = psi_and_gradient(g.point, g.inward_normal, g.point_jacobian(), -g.normal_jacobian(), c0, torque_length)
        metric = np.swapaxes(g.metric, 1, 2) @ g.metric
        d = -np.linalg.solve(metric, grad[..., None])[..., 0]
        speed = float(np.max(np.linalg.norm(np.einsum("kij,kj->ki", g.metric, d), axis=1)))
        return _Evaluation(psi, d, float(np.sum(grad * d)), speed, g.point, g.inward_normal)

    def retract(uv: FloatArray, ev: _Evaluation, t: float) -> FloatArray:
        return _bounded_project(chart, uv + t * ev.direction)

    uv0 = _bounded_project(chart, np.asarray(start, dtype=float))
    return _descend(evaluate, retract, lambda uv: uv, uv0, length=torque_length,
                    max_iterations=max_iterations, tolerance=tolerance)


def synthesize_on_mesh(
    body: Any,
    start: ArrayLike,
    reference: ArrayLike,
    torque_length: float,
    *,
    max_iterations: int = 200,
    tolerance: float = SYNTHESIS_PSI_TOL,
) -> SynthesisResult:
    """Minimise ψ over k contacts on a :class:`~graspcli.geometry.mesh.MeshBody`.

    ``start`` (k, 3) points are taken to their nearest surface points first.
    Contacts move in their tangent planes with the estimated curvature
    (:attr:`MeshBody.shape_operators`) in the gradient, then back onto the mesh.
    """
    c0 = np.asarray(reference, dtype=float)
    m = body.mesh
    V, F, Nv, S = m.vertices, m.faces, m.vertex_normals, body.shape_operators

    def evaluate(state: tuple[FloatArray, FloatArray]) -> _Evaluation:
        pts, face = state
        g = mesh_surface_geometry(V, F, Nv, S, face, pts)
        X = g.tangents
        psi, grad = psi_and_gradient(g.point, g.inward_normal, X, -(g.shape @ X), c0, torque_length)
        d = -grad
        speed = float(np.max(np.linalg.norm(d, axis=1)))
        return _Evaluation(psi, np.einsum("kij,kj->ki", X, d), float(np.sum(grad * d)), speed, g.point, g.inward_normal)

    def retract(state: tuple[FloatArray, FloatArray], ev: _Evaluation, t: float) -> tuple[FloatArray, FloatArray]:
        q, _, face = body.nearest_faces(state[0] + t * ev.direction)
        return q, face

    q0, _, f0 = body.nearest_faces(np.asarray(start, dtype=float))
    return _descend(evaluate, retract, lambda s: None, (q0, f0), length=torque_length,
                    max_iterations=max_iterations, tolerance=tolerance)
