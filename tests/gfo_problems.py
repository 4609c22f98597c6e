"""Shared grasp-force optimisation (GFO) test problems, seeded, with known structure.

GFO is the choice of contact forces by the LMI objectives of :mod:`graspcli.forces` (MLS §5.6 and the
DEXMART project's online grasp-force optimisation); the constants ``GFO_*`` of :mod:`graspcli.tol` serve it.
"""
from __future__ import annotations

import numpy as np

from graspcli.closure import force_closure
from graspcli.contact.models import Contact
from graspcli.wrench.system import WrenchSystem

MASS, G = 0.3, 9.81


def cube_four_point() -> WrenchSystem:
    """The reference r-cube4-point grasp: 0.3 kg, mu 0.3, min Σfn = m g / mu = 9.81 N."""
    pos = [[0.03, 0, 0.01], [-0.03, 0, 0.01], [0, 0.03, -0.01], [0, -0.03, -0.01]]
    nrm = [[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0]]
    cs = tuple(Contact(np.array(p, float), np.array(n, float), "point", 0.3) for p, n in zip(pos, nrm))
    return WrenchSystem(cs, np.array([0, 0, -MASS * G, 0, 0, 0]), np.zeros(3), 0.05196152422706632)


def random_closure_grasp(rng: np.random.Generator, k: int, model: str = "point", load: float = 1.0) -> WrenchSystem:
    """k contacts on a sphere of radius 5 cm (inward normals) forming a force-closure grasp."""
    while True:
        d = rng.normal(size=(k, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        models = [model] * k if model != "mixed" else [("point", "soft", "frictionless")[i % 3] for i in range(k)]
        cs = tuple(
            Contact(0.05 * di, -di, m, mu=float(rng.uniform(0.4, 0.9)), mu_torsion=float(rng.uniform(0.002, 0.01)))
            for di, m in zip(d, models)
        )
        w = np.concatenate((load * rng.normal(size=3), 0.02 * load * rng.normal(size=3)))
        sysm = WrenchSystem(cs, w, np.zeros(3), 0.05)
        if force_closure(sysm).force_closure:
            return sysm


def grasps(seed: int, count: int, k: int, model: str = "point") -> list[WrenchSystem]:
    rng = np.random.default_rng(seed)
    return [random_closure_grasp(rng, k, model) for _ in range(count)]


def relative_gap(a: float, b: float) -> float:
    return abs(a - b) / max(1.0, abs(a), abs(b))
