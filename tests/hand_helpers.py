"""Shared pieces of the hand tests: shipped hands, finite differences, CLI runs."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent.parent
HANDS = ROOT / "hands"
SPECS = ROOT / "specs"
SHIPPED_HANDS = sorted(HANDS.glob("*.yaml"))
HAND_SPECS = sorted(p for p in SPECS.glob("*.yaml") if "hand" in yaml.safe_load(p.read_text()))


def random_theta(chain, rng: np.random.Generator) -> np.ndarray:
    """Joint values drawn inside the limits (±π / ±0.1 m where a side is unlimited)."""
    lim = chain.limits
    lo = np.where(np.isfinite(lim[:, 0]), lim[:, 0], -np.pi)
    hi = np.where(np.isfinite(lim[:, 1]), lim[:, 1], np.pi)
    return rng.uniform(lo, hi)


def fd_spatial_jacobian(chain, theta: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """(ġ g⁻¹)^∨ per joint by central differences of forward kinematics alone."""
    g = chain.forward(theta)
    ginv = np.linalg.inv(g)
    J = np.zeros((6, chain.n))
    for j in range(chain.n):
        d = np.zeros(chain.n)
        d[j] = h
        dg = (chain.forward(theta + d) - chain.forward(theta - d)) / (2 * h)
        xi = dg @ ginv
        J[:, j] = [xi[0, 3], xi[1, 3], xi[2, 3], xi[2, 1], xi[0, 2], xi[1, 0]]
    return J


def fd_point_motion(chain, theta: np.ndarray, point: np.ndarray, h: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """(3, n) velocity of a point fixed to the fingertip and (3, n) angular velocity, by differences."""
    g0 = chain.forward(theta)
    local = np.linalg.solve(g0, np.append(point, 1.0))
    V, W = np.zeros((3, chain.n)), np.zeros((3, chain.n))
    for j in range(chain.n):
        d = np.zeros(chain.n)
        d[j] = h
        gp, gm = chain.forward(theta + d), chain.forward(theta - d)
        V[:, j] = ((gp @ local)[:3] - (gm @ local)[:3]) / (2 * h)
        dR = (gp[:3, :3] - gm[:3, :3]) / (2 * h) @ g0[:3, :3].T
        W[:, j] = [dR[2, 1], dR[0, 2], dR[1, 0]]
    return V, W


def gripper_spec(tmp_path: Path, name: str, hand: str = "parallel-jaw", **over) -> Path:
    """specs/sampling/mug-parallel-jaw.yaml written to ``tmp_path`` as ``name``, with ``hand`` and sections merged from ``over``.

    A mapping merges into the section (a None value removes that key); anything else replaces it.
    """
    doc = yaml.safe_load((SPECS / "sampling" / "mug-parallel-jaw.yaml").read_text())
    doc["name"] = name
    doc["object"]["mesh"] = str(ROOT / "meshes" / "mug.ply")
    doc["hand"] = str(HANDS / f"{hand}.yaml")
    for key, val in over.items():
        if isinstance(val, dict) and isinstance(doc.get(key), dict):
            doc[key] = {k: v for k, v in {**doc[key], **val}.items() if v is not None}
        else:
            doc[key] = val
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path
