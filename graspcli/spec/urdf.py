"""URDF files → finger chains in product-of-exponentials form (read with yourdfpy).

A finger is the path of joints from the hand's palm link to a fingertip
link. Walking it at θ = 0 composes each joint's ``origin``; a moving joint's
axis and position in the palm frame at that point give its twist, and the
composed transform at the tip link (moved by ``tip_offset``) is the chain's
home pose g(0). Only fixed, revolute, continuous and prismatic joints can lie
on a finger.

A ``<mimic joint=J multiplier=m offset=o>`` joint is coupled: θ = m·θ_J + o
(URDF defaults m = 1, o = 0). Mimic chains are resolved to the actuated joint
at their end (θ = m₁m₂·θ + m₁o₂ + o₁), which must lie on a finger of the
hand (:class:`graspcli.hands.model.Coupling`).

``<collision>`` elements of the links below the palm become the hand's
collision bodies (:func:`urdf_bodies`): boxes, spheres, cylinders and meshes
(scaled), posed in the palm frame at zero joint values and fixed to the
palm or to the finger whose joints lie between the palm and the link.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspcli.errors import Problem
from graspcli.hands.bodies import CollisionBody
from graspcli.hands.chain import Chain, Joint, JointType
from graspcli.hands.model import Coupling
from graspcli.geometry.se3 import pose, prismatic_twist, revolute_twist
from graspcli.tol import ZERO_NORMAL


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
        axis = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, dtype=float)
        na = float(np.linalg.norm(axis))
        if na <= ZERO_NORMAL:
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
        elif j.mimic is not None:  # driven through its master: no actuator of its own to limit
            tau = float(lim.effort) if lim is not None and lim.effort is not None and lim.effort > 0 else np.inf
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


def urdf_couplings(urdf, path: Path, hand_path: str, chains: list[Chain | None], wheres: list[str],
                   problems: list[Problem]) -> tuple[Coupling, ...]:
    """The couplings of every mimic joint on the hand's fingers, resolved to actuated joints."""
    joints = {j.name: j for j in urdf.robot.joints}
    on_hand = {n for c in chains if c is not None for n in c.names}
    out = []
    for chain, where in zip(chains, wheres):
        if chain is None:
            continue
        for name in chain.names:
            j = joints[name]
            if j.mimic is None:
                continue
            m, o, cur, seen = 1.0, 0.0, j, {name}
            while cur.mimic is not None:  # θ_cur = mult·θ_next + off
                nxt = cur.mimic.joint
                mult = 1.0 if cur.mimic.multiplier is None else float(cur.mimic.multiplier)
                off = 0.0 if cur.mimic.offset is None else float(cur.mimic.offset)
                m, o = m * mult, m * off + o
                if nxt not in joints:
                    problems.append(Problem(hand_path, f"{where}.tip_link", f"joint {cur.name!r} mimics {nxt!r}, which is not in {path}"))
                    cur = None
                    break
                if nxt in seen:
                    problems.append(Problem(hand_path, f"{where}.tip_link", f"joint {name!r}: its mimic joints form a loop through {nxt!r} in {path}"))
                    cur = None
                    break
                seen.add(nxt)
                cur = joints[nxt]
            if cur is None:
                continue
            if cur.name not in on_hand:
                problems.append(Problem(hand_path, f"{where}.tip_link", f"joint {name!r} mimics {cur.name!r}, which is on no finger of the hand; "
                                        "the actuated joint of a coupled finger must be on one of the hand's fingers"))
                continue
            if not (np.isfinite(m) and np.isfinite(o)):
                problems.append(Problem(hand_path, f"{where}.tip_link", f"joint {name!r} has a non-finite mimic multiplier or offset in {path}"))
                continue
            if m == 0.0:
                jj = chain.joints[chain.names.index(name)]
                if not jj.lower <= o <= jj.upper:
                    problems.append(Problem(hand_path, f"{where}.tip_link", f"joint {name!r} is held at {o:g} by its mimic multiplier 0, "
                                            f"outside its limits [{jj.lower:g}, {jj.upper:g}]"))
                    continue
            out.append(Coupling(name, cur.name, m, o))
    return tuple(out)


def _mesh_file(filename: str, urdf_path: Path) -> tuple[Path | None, list[Path]]:
    """Where a URDF mesh ``filename`` is (``package://``, ``file://`` or relative to the URDF), and where it was looked for."""
    base = urdf_path.parent
    tried: list[Path] = []
    if filename.startswith("file://"):
        tried.append(Path(filename[len("file://"):]))
    elif filename.startswith("package://"):
        rest = filename[len("package://"):]
        pkg, _, sub = rest.partition("/")
        for root in (base, *list(base.parents)[:3]):
            tried += [root / sub, root / pkg / sub]
    else:
        tried.append(base / filename)
    for t in tried:
        if t.is_file():
            return t, tried
    return None, tried


def _geometry_body(geom, name: str, g: np.ndarray, link: int, pad: bool, urdf_path: Path,
                   files: list[str]) -> tuple[CollisionBody | None, str | None]:
    """A CollisionBody of one URDF ``<geometry>`` (or the reason it cannot be one); a mesh file it reads is appended to ``files`` once."""
    if geom is None:
        return None, "has no geometry"
    if geom.box is not None:
        return CollisionBody(name, "box", tuple(np.asarray(geom.box.size, dtype=float)), g, link, pad, source="urdf"), None
    if geom.sphere is not None:
        return CollisionBody(name, "sphere", (float(geom.sphere.radius),), g, link, pad, source="urdf"), None
    if geom.cylinder is not None:
        return CollisionBody(name, "cylinder", (float(geom.cylinder.radius), float(geom.cylinder.length)), g, link, pad, source="urdf"), None
    if geom.mesh is not None:
        found, tried = _mesh_file(geom.mesh.filename, urdf_path)
        if found is None:
            return None, f"mesh {geom.mesh.filename!r} is not found (looked for {', '.join(map(str, tried[:4]))})"
        import trimesh

        try:
            mesh = trimesh.load(found, force="mesh", process=False)
        except Exception as exc:  # trimesh raises many kinds on bad files
            return None, f"mesh {str(found)!r} does not load: {_first_line(exc)}"
        scale = geom.mesh.scale
        sc = np.ones(3) if scale is None else np.broadcast_to(np.asarray(scale, dtype=float), (3,))
        v = np.asarray(mesh.vertices, dtype=float) * sc
        faces = np.asarray(mesh.faces, dtype=np.int64)
        if len(faces) == 0:
            return None, f"mesh {str(found)!r} has no triangles"
        ext = np.ptp(v, axis=0)
        if str(found) not in files:  # one mesh under several links: the file once
            files.append(str(found))
        return CollisionBody(name, "mesh", tuple(ext), g, link, pad, v, faces, source="urdf"), None
    return None, "has an empty geometry"


def urdf_bodies(urdf, path: Path, hand_path: str, palm_link: str | None, chains: list[Chain | None],
                wheres: list[str], problems: list[Problem], use_palm: bool = True,
                use_fingers: list[bool] | None = None, files: list[str] | None = None,
                ) -> tuple[tuple[CollisionBody, ...], list[tuple[CollisionBody, ...]]]:
    """Collision bodies of the palm and of each finger from the URDF's ``<collision>`` elements.

    Every link in the palm link's subtree is visited with its pose in the
    palm frame at zero joint values and the moving joints between the palm
    and it. No moving joint: a palm body. Moving joints that begin one
    finger's chain (its first j joints): a body of that finger after joint
    j; j = n (it moves with the fingertip) makes it a ``pad``. Links below
    joints on no finger (a linkage the hand file does not model) give no
    body. Bodies are named ``LINK.collision[k]`` (or the element's name).
    A mesh that cannot be found or loaded is a problem, located at the
    finger (or ``palm``) it would belong to. Owners whose ``use_*`` flag is
    false (the hand file gives their bodies) are not read at all. The mesh
    files read are appended to ``files`` (when given), each once, in the
    order visited, for the run record and ``--resume``.
    """
    use_fingers = [True] * len(chains) if use_fingers is None else list(use_fingers)
    files = [] if files is None else files
    palm = palm_link or _root_link(urdf)
    children: dict[str, list] = {}
    for j in urdf.robot.joints:
        children.setdefault(j.parent, []).append(j)
    finger_of = {}
    for i, c in enumerate(chains):
        if c is not None:
            for k, n in enumerate(c.names):
                finger_of[n] = (i, k)
    palm_bodies: list[CollisionBody] = []
    fingers: list[list[CollisionBody]] = [[] for _ in chains]
    stack = [(palm, np.eye(4), ())]
    seen = set()
    used: set[str] = set()
    while stack:
        link, T, moving = stack.pop(0)
        if link in seen:
            continue
        seen.add(link)
        owner = None  # (finger index, joints it moves with)
        skip = False
        if moving:
            i0, _ = finger_of.get(moving[0], (None, None))
            c = chains[i0] if i0 is not None else None
            if c is None or tuple(c.names[: len(moving)]) != tuple(moving):
                skip = True
            else:
                owner = (i0, len(moving))
                skip = not use_fingers[i0]
        elif not use_palm:
            skip = True
        lk = urdf.link_map[link]
        if not skip:
            for k, col in enumerate(lk.collisions or []):
                name = col.name or f"{link}.collision[{k}]"
                while name in used:
                    name = f"{name}'"
                g = T @ (np.eye(4) if col.origin is None else np.asarray(col.origin, dtype=float))
                if owner is None:
                    body, why = _geometry_body(col.geometry, name, g, 0, False, path, files)
                    where = "palm"
                else:
                    i, nj = owner
                    body, why = _geometry_body(col.geometry, name, g, nj, nj == chains[i].n, path, files)
                    where = wheres[i]
                if body is None:
                    problems.append(Problem(hand_path, f"{where}.bodies", f"link {link!r} collision[{k}] in {path}: {why}; "
                                            "give the bodies in the hand file instead"))
                    continue
                used.add(name)
                (palm_bodies if owner is None else fingers[owner[0]]).append(body)
        for j in children.get(link, []):
            mv = moving if j.type == "fixed" else (*moving, j.name)
            stack.append((j.child, T @ _origin(j), mv))
    return tuple(palm_bodies), [tuple(b) for b in fingers]
