#!/usr/bin/env python3
"""Write hands/anthropomorphic-postures.csv: grasp postures of the anthropomorphic hand.

A small grasp taxonomy in the manner of the DEXMART posture set (36 grasps
reproduced with the hand): power grasps of spheres and of cylinders across
the palm, precision grasps of small spheres, thumb–index pinches and
open-hand postures, over a range of object sizes and positions. Each grasp
is made the way a hand closes on an object: every finger moves along its
closing path from an open posture to a closed one (power grasps flex the
joints of a finger alike, precision grasps mostly at the knuckle; the thumb
turns, abducts and flexes towards the fingers) and stops where its
fingertip sphere first touches the object. A finger whose path misses the
object closes completely; fingers a grasp does not use (a pinch's middle and
ring) tuck in. The set is deterministic: run the script again to regenerate
the same file.

Usage: python scripts/make_postures.py [OUT]
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from graspcli.spec.hand import load_hand  # noqa: E402

#: Closed postures (abduction, mcp, pip, dip) [rad] of a finger for each grasp type:
#: power flexes a finger's joints alike, precision mostly at the knuckle.
FINGER_CLOSED = {"power": (1.6, 1.75, 1.25), "precision": (1.45, 0.6, 0.35), "tuck": (1.6, 1.75, 1.4)}
#: The thumb's open and closed postures (rot, abd, mcp, ip) [rad]: it turns
#: towards the fingers as it flexes, wrapping low over the palm in a power
#: grasp and meeting the fingertips higher up in a precision grasp.
THUMB_OPEN = (0.0, 0.2, 0.0, 0.0)
THUMB_CLOSED = {"power": (1.0, 0.5, 1.4, 1.5), "precision": (1.0, 0.2, 1.0, 0.3), "tuck": (1.0, 0.5, 1.4, 1.5)}
#: The palm's front face is at y = 0.0125 m (hands/anthropomorphic.urdf's palm box).
PALM_FRONT = 0.0125
#: Closing paths are searched on this many steps before the contact is refined by bisection.
PATH_STEPS = 400


def closing_path(finger, kind: str, spread: float):
    """θ(s), s ∈ [0, 1]: the finger's joints from open (s = 0) to closed (s = 1)."""
    lim = finger.chain.limits
    if finger.name == "thumb":
        a, b = np.array(THUMB_OPEN), np.array(THUMB_CLOSED[kind])
    else:
        a = np.array([spread, 0.0, 0.0, 0.0])
        b = np.array([spread, *FINGER_CLOSED[kind]])
    return lambda s: np.clip(a + s * (b - a), lim[:, 0], lim[:, 1])


def close_on(finger, path, distance) -> tuple[np.ndarray, bool]:
    """The first posture along ``path`` where the fingertip sphere touches the object.

    ``distance(p)`` is the signed distance [m] of a point to the object's
    surface (negative inside). Returns (θ, touched).
    """
    gap = lambda s: distance(finger.chain.forward(path(s))[:3, 3]) - finger.radius  # noqa: E731
    grid = np.linspace(0.0, 1.0, PATH_STEPS + 1)
    for s0, s1 in zip(grid[:-1], grid[1:]):
        if gap(s1) <= 0.0 < gap(s0):
            for _ in range(60):  # bisection to far below a micrometre
                sm = 0.5 * (s0 + s1)
                s0, s1 = (sm, s1) if gap(sm) > 0.0 else (s0, sm)
            return path(s1), True
    return path(1.0), False


def sphere(centre, r):
    c = np.asarray(centre, dtype=float)
    return lambda p: float(np.linalg.norm(p - c) - r)


def cylinder_x(centre, r):
    """A cylinder across the palm (axis along x)."""
    c = np.asarray(centre, dtype=float)
    return lambda p: float(np.hypot(p[1] - c[1], p[2] - c[2]) - r)


def grasp(hand, kind: str, spread: float, distance, fingers) -> tuple[np.ndarray, list[str]]:
    """A posture (hand joint order) and the fingers whose path missed the object."""
    out, missed = [], []
    for f in hand.fingers:
        side = {"index": 1.0, "middle": 0.0, "ring": -1.0}.get(f.name, 0.0)
        if f.name in fingers:
            th, touched = close_on(f, closing_path(f, kind, side * spread), distance)
            if not touched:
                missed.append(f.name)
        else:
            th = closing_path(f, "tuck", 0.0)(0.8)
        out.append(th)
    return np.concatenate(out), missed


def postures(hand) -> list[tuple[str, np.ndarray, list[str]]]:
    """The posture set: (name, joints in hand order, fingers that missed the object)."""
    rows = []
    all4 = ("thumb", "index", "middle", "ring")
    tripod = ("thumb", "index", "middle")
    for r in (0.030, 0.035, 0.040, 0.045, 0.050):  # a ball in the palm
        for z, spread in ((0.09, 0.0), (0.10, 0.2)):
            c = (0.0, PALM_FRONT + r + 0.01, z)
            q, miss = grasp(hand, "power", spread, sphere(c, r), all4)
            rows.append((f"power-sphere-r{r * 1000:.0f}mm-z{z * 1000:.0f}mm", q, miss))
    for r, y, z in ((0.020, 0.0425, 0.08), (0.020, 0.0525, 0.09), (0.025, 0.0375, 0.08), (0.025, 0.0475, 0.09),
                    (0.030, 0.0425, 0.09), (0.030, 0.0525, 0.08)):  # a bar across the palm
        q, miss = grasp(hand, "power", 0.0, cylinder_x((0.0, y, z), r), all4)
        rows.append((f"power-cylinder-r{r * 1000:.0f}mm-y{y * 1000:.1f}mm", q, miss))
    for r, y, spread in ((0.015, 0.09, -0.2), (0.015, 0.09, 0.0), (0.020, 0.08, -0.2), (0.020, 0.09, 0.0),
                         (0.025, 0.08, 0.0), (0.025, 0.09, -0.2)):  # a small ball in three fingertips
        q, miss = grasp(hand, "precision", spread, sphere((0.015, y, 0.12), r), tripod)
        rows.append((f"tripod-sphere-r{r * 1000:.0f}mm-y{y * 1000:.0f}mm-abd{spread:+.1f}", q, miss))
    for k, (x, y, z) in enumerate(((0.02, 0.09, 0.11), (0.02, 0.10, 0.09), (0.02, 0.10, 0.11), (0.03, 0.10, 0.09),
                                   (0.03, 0.10, 0.11))):  # a bead between thumb and index
        q, miss = grasp(hand, "precision", 0.0, sphere((x, y, z), 0.008), ("thumb", "index"))
        rows.append((f"pinch-{k + 1}", q, miss))
    for k, (spread, closure) in enumerate(((0.0, 0.0), (0.15, 0.1), (0.3, 0.0), (0.35, 0.2), (0.1, 0.3))):
        q = np.concatenate([closing_path(f, "power", {"index": 1.0, "ring": -1.0}.get(f.name, 0.0) * spread)(closure)
                            for f in hand.fingers])
        rows.append((f"open-{k + 1}", q, []))
    return rows


def main(argv: list[str]) -> int:
    out = Path(argv[1]) if len(argv) > 1 else ROOT / "hands" / "anthropomorphic-postures.csv"
    hand, _ = load_hand(ROOT / "hands" / "anthropomorphic.yaml")
    rows = postures(hand)
    lines = ["posture," + ",".join(hand.joint_names)]
    for name, q, missed in rows:
        lines.append(name + "," + ",".join(f"{v:.6f}" for v in q))
        if missed:
            print(f"{name}: the closing path of {', '.join(missed)} misses the object (closed fully)", file=sys.stderr)
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {out} ({len(rows)} postures)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
