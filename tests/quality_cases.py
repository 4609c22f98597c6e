"""Grasps with known answers for the quality tests (imported by tests/test_quality_*.py)."""
from __future__ import annotations

import numpy as np

from graspcli.closure import force_closure
from graspcli.contact.models import Contact
from graspcli.wrench.system import WrenchSystem

#: r-cube4-point (shared reference case): λ given, four point contacts, mu = 0.3.
CUBE4_LAMBDA = 0.05196152422706632


def cube4(load: bool = True) -> WrenchSystem:
    P = [[0.03, 0, 0.01], [-0.03, 0, 0.01], [0, 0.03, -0.01], [0, -0.03, -0.01]]
    N = [[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0]]
    w = np.array([0, 0, -0.3 * 9.81, 0, 0, 0]) if load else np.zeros(6)
    return WrenchSystem([Contact(np.array(p, float), np.array(n, float), "point", 0.3) for p, n in zip(P, N)], w, np.zeros(3), CUBE4_LAMBDA)


def soft_box(model: str = "soft") -> WrenchSystem:
    """MLS §5.2 soft-finger box grasp (r-mls-soft-box): λ = half-width."""
    cs = [
        Contact(np.array([0, -0.05, 0.0]), np.array([0, 1, 0.0]), model, 0.6, 0.01),
        Contact(np.array([0, 0.05, 0.0]), np.array([0, -1, 0.0]), model, 0.6, 0.01),
    ]
    return WrenchSystem(cs, np.array([0, 0, -0.2 * 9.81, 0, 0, 0]), np.zeros(3), 0.05)


def antipodal_point() -> WrenchSystem:
    """r-antipodal-point: rank G = 5, not force closure."""
    cs = [
        Contact(np.array([0, -0.05, 0.0]), np.array([0, 1, 0.0]), "point", 0.6),
        Contact(np.array([0, 0.05, 0.0]), np.array([0, -1, 0.0]), "point", 0.6),
    ]
    return WrenchSystem(cs, np.array([0, 0, -0.2 * 9.81, 0, 0, 0]), np.zeros(3), 0.05)


def equator(n: int, mu: float = 0.5, radius: float = 0.04, model: str = "point") -> WrenchSystem:
    """n evenly spaced contacts on a sphere's equator, normals at the centre, λ = r."""
    th = 2 * np.pi * np.arange(n) / n
    cs = [Contact(radius * np.array([np.cos(t), np.sin(t), 0.0]), -np.array([np.cos(t), np.sin(t), 0.0]), model, mu, 0.005 if model != "point" else 0.0) for t in th]
    return WrenchSystem(cs, np.zeros(6), np.zeros(3), radius)


def planar_antipodal(mu: float, radius: float = 0.05) -> WrenchSystem:
    """Two planar point contacts across a disk, λ = r."""
    cs = [Contact(np.array([radius, 0.0]), np.array([-1.0, 0.0]), "point", mu), Contact(np.array([-radius, 0.0]), np.array([1.0, 0.0]), "point", mu)]
    return WrenchSystem(cs, np.array([0.0, -0.2 * 9.81, 0.0]), np.zeros(2), radius)


def random_closed(rng: np.random.Generator, k: int = 4, model: str = "point", planar: bool = False) -> WrenchSystem:
    """A random force-closure grasp of a unit sphere (normals tilted off the radius)."""
    d = 2 if planar else 3
    while True:
        p = rng.normal(size=(k, d))
        p /= np.linalg.norm(p, axis=1)[:, None]
        cs = [Contact(pi, -pi + 0.4 * rng.normal(size=d), model, rng.uniform(0.3, 0.8), 0.02 if "soft" in model else 0.0) for pi in p]
        s = WrenchSystem(cs, np.zeros(d * (d + 1) // 2), np.zeros(d), 1.0)
        if force_closure(s).force_closure:
            return s


def random_rotation(rng: np.random.Generator, d: int = 3) -> np.ndarray:
    Q, R = np.linalg.qr(rng.normal(size=(d, d)))
    Q = Q * np.sign(np.diag(R))
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    return Q
