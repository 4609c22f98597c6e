"""URDF files → finger chains in product-of-exponentials form (read with yourdfpy).

A finger is the path of joints from the hand's palm link to a fingertip
link. Walking it at θ = 0 composes each joint's ``origin``; a moving joint's
axis and position in the palm frame at that point give its twist, and the
composed transform at the tip link (moved by ``tip_offset``) is the chain's
home pose g(0). Only fixed, revolute, continuous and prismatic joints can lie
on a finger; mimic joints (coupled fingers) are not modelled.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspcli.errors import Problem
from graspcli.hands.chain import Chain, Joint, JointType
from graspcli.hands.se3 import pose, prismatic_twist, revolute_twist


@dataclass(frozen=True)
class UrdfFinger:
    """What a hand file asks of the URDF for one finger (``where`` is its field path)."""

    where: str
    base_link: str | None
    tip_link: str
    tip_offset: tuple[float, ...]
    max_torque: dict[str, float] | float | None


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def read_urdf(path: Path, hand_path: str, field: str = "urdf"):
    """Parse ``path`` with yourdfpy (no meshes, no scene graph).

    Returns ``(urdf, problems)``; ``urdf`` is None when the file cannot be used.
    A file that is not well-formed XML is refused before yourdfpy sees it,
    since yourdfpy would otherwise fall back to a recovering parser and
    silently drop what it could not read.
    """
    if not path.is_file():
        return None, [Problem(hand_path, field, f"URDF file not found: {path}")]
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        line, col = exc.position
        msg = _first_line(exc).split(":")[0]
        return None, [Problem(hand_path, field, f"URDF {path} does not parse: line {line}, column {col + 1}: {msg}")]
    if root.tag != "robot":
        return None, [Problem(hand_path, field, f"URDF {path} does not parse: the root element is <{root.tag}>, expected <robot>")]
    import logging

    import yourdfpy

    logging.getLogger("yourdfpy").setLevel(logging.CRITICAL)  # its own error log would go to stderr
    try:
        urdf = yourdfpy.URDF.load(
            str(path), build_scene_graph=False, build_collision_scene_graph=False,
            load_meshes=False, load_collision_meshes=False,
        )
    except Exception as exc:  # yourdfpy raises many kinds on bad input
        return None, [Problem(hand_path, field, f"URDF {path} does not parse: {_first_line(exc)}")]
    problems = []
    for j in urdf.robot.joints:
        if j.parent not in urdf.link_map or j.child not in urdf.link_map:
            problems.append(Problem(hand_path, field, f"URDF {path}: joint {j.name!r} connects a link that does not exist ({j.parent!r} → {j.child!r})"))
    return (None if problems else urdf), problems


def _root_link(urdf) -> str:
    children = {j.child for j in urdf.robot.joints}
    roots = [lk.name for lk in urdf.robot.links if lk.name not in children]
    return roots[0] if roots else urdf.robot.links[0].name


def _path(urdf, ancestor: str, link: str) -> list | None:
    """Joints from ``ancestor`` down to ``link`` (None if ``ancestor`` is not above it)."""
    parent_joint = {j.child: j for j in urdf.robot.joints}
    out = []
    cur = link
    seen = set()
    while cur != ancestor:
        j = parent_joint.get(cur)
        if j is None or cur in seen:
            return None
        seen.add(cur)
        out.append(j)
        cur = j.parent
    return out[::-1]


def _link_list(urdf, limit: int = 12) -> str:
    names = [lk.name for lk in urdf.robot.links]
    return ", ".join(names[:limit]) + (", …" if len(names) > limit else "")


def urdf_chains(urdf, path: Path, hand_path: str, palm_link: str | None,
                fingers: list[UrdfFinger]) -> tuple[list[Chain | None], list[Problem]]:
    """One chain per finger in the palm link's frame, or the problems found."""
    problems: list[Problem] = []
    palm = palm_link or _root_link(urdf)
    if palm not in urdf.link_map:
        return [None] * len(fingers), [Problem(hand_path, "palm_link", f"link {palm!r} is not in {path} (links: {_link_list(urdf)})")]
    chains: list[Chain | None] = []
    for f in fingers:
        chains.append(_chain(urdf, path, hand_path, palm, f, problems))
    return chains, problems


def _chain(urdf, path: Path, hand_path: str, palm: str, f: UrdfFinger, problems: list[Problem]) -> Chain | None:
    def bad(field: str, msg: str) -> None:
        problems.append(Problem(hand_path, f"{f.where}.{field}", msg))

    if f.tip_link not in urdf.link_map:
        bad("tip_link", f"link {f.tip_link!r} is not in {path} (links: {_link_list(urdf)})")
        return None
    base = f.base_link or palm
    if base not in urdf.link_map:
        bad("base_link", f"link {base!r} is not in {path} (links: {_link_list(urdf)})")
        return None
    to_base = _path(urdf, palm, base)
    if to_base is None:
        bad("base_link", f"link {base!r} is not below the palm link {palm!r} in {path}")
        return None
    moving = [j for j in to_base if j.type != "fixed"]
    if moving:
        bad("base_link", f"joints between the palm link {palm!r} and {base!r} must be fixed; {moving[0].name!r} is {moving[0].type}")
        return None
    finger = _path(urdf, base, f.tip_link)
    if finger is None:
        bad("tip_link", f"link {f.tip_link!r} is not below the base link {base!r} in {path}")
        return None
    overrides = f.max_torque if isinstance(f.max_torque, dict) else {}
    for name in overrides:
        if name not in {j.name for j in finger}:
            bad(f"max_torque.{name}", f"joint {name!r} is not on this finger (its joints: {', '.join(j.name for j in finger if j.type != 'fixed')})")
    T = np.eye(4)
    for j in to_base:
        T = T @ _origin(j)
    joints: list[Joint] = []
    ok = True
    for j in finger:
        T = T @ _origin(j)
        if j.type == "fixed":
            continue
        if j.type not in ("revolute", "continuous", "prismatic"):
            bad("tip_link", f"joint {j.name!r} on the finger is of type {j.type!r}; a finger takes revolute, continuous, prismatic or fixed joints")
            ok = False
            continue
        if j.mimic is not None:
            bad("tip_link", f"joint {j.name!r} mimics {j.mimic.joint!r}; coupled (mimic) joints are not supported")
            ok = False
            continue
        axis = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, dtype=float)
        na = float(np.linalg.norm(axis))
        if na <= 1e-12:
            bad("tip_link", f"joint {j.name!r} has a zero axis in {path}")
            ok = False
            continue
        w = T[:3, :3] @ (axis / na)
        lim = j.limit
        lo = hi = None
        if j.type != "continuous" and lim is not None:
            lo, hi = lim.lower, lim.upper
        lo = -np.inf if lo is None else float(lo)
        hi = np.inf if hi is None else float(hi)
        if lo > hi:
            bad("tip_link", f"joint {j.name!r} has lower limit {lo:g} above upper limit {hi:g} in {path}")
            ok = False
            continue
        if isinstance(f.max_torque, (int, float)):
            tau = float(f.max_torque)
        elif j.name in overrides:
            tau = float(overrides[j.name])
        else:
            tau = float(lim.effort) if lim is not None and lim.effort is not None else 0.0
            if not tau > 0:
                bad("max_torque", f"joint {j.name!r} has no positive effort limit in {path}; give max_torque for it")
                ok = False
                continue
        kind = JointType.PRISMATIC if j.type == "prismatic" else JointType.REVOLUTE
        xi = prismatic_twist(w) if kind is JointType.PRISMATIC else revolute_twist(w, T[:3, 3])
        joints.append(Joint(j.name, kind, xi, lo, hi, tau))
    if not ok:
        return None
    if not joints:
        bad("tip_link", f"no moving joint between {base!r} and {f.tip_link!r} in {path}")
        return None
    home = T @ pose(None, f.tip_offset)
    return Chain(tuple(joints), home)


def _origin(joint) -> np.ndarray:
    return np.eye(4) if joint.origin is None else np.asarray(joint.origin, dtype=float)
