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

Where the file is read (:func:`read_urdf`) it is checked as a whole: every
link and joint is named, and uniquely; every number yourdfpy would read is
one, finite (a limit may be ±inf on its open side), of magnitude at most
``MAX_ABS_NUMBER`` where it is a length, angle, axis or scale, and positive
where it is a collision extent, radius or length; each ``<geometry>`` holds
one known shape; and the joints form a tree (each link the child of at most
one joint, no loop, one root link). Each fault is one problem naming the
link or joint and the element (``link 'hand' collision[0] box size``), so
that nothing malformed reaches the chains and bodies built from the file.

The URDF and each collision mesh are read once, as bytes, and parsed from
those bytes; their sha256 go into the ``digests`` the caller gives, the
digests the run record keeps: a file replaced while the hand is read is
never recorded with bytes the hand was not built from, and a mesh read
again (one file under several links) that holds other bytes is refused
(:func:`graspcli.spec.meshes.changed_message`).
"""
from __future__ import annotations

import io
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspcli.errors import Problem
from graspcli.hands.bodies import CollisionBody
from graspcli.hands.chain import Chain, Joint, JointType
from graspcli.hands.model import Coupling
from graspcli.geometry.se3 import pose, prismatic_twist, revolute_twist
from graspcli.tol import MAX_ABS_NUMBER, ZERO_NORMAL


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


class FileChanged(Exception):
    """A file read a second time for one hand held other bytes (its message: :func:`graspcli.spec.meshes.changed_message`)."""


def read_urdf(path: Path, hand_path: str, field: str = "urdf", digests: dict[str, str] | None = None):
    """Parse ``path`` with yourdfpy (no meshes, no scene graph).

    Returns ``(urdf, problems)``; ``urdf`` is None when the file cannot be used.
    A file that is not well-formed XML is refused before yourdfpy sees it,
    since yourdfpy would otherwise fall back to a recovering parser and
    silently drop what it could not read; so is one with a malformed element
    or number (:func:`_element_problems`), and, once read, one whose joints
    do not form a tree (:func:`_tree_problems`).

    The file is read once (:func:`graspcli.spec.meshes.read_file_bytes`);
    both parses are of those bytes, and ``digests``, when given, gets their
    sha256 under ``str(path)``.
    """
    from graspcli.spec.meshes import read_file_bytes, record_digest

    if not path.is_file():
        return None, [Problem(hand_path, field, f"URDF file not found: {path}")]
    try:
        data = read_file_bytes(path, ValueError, "URDF file")
        record_digest(digests, path, data, FileChanged)
    except (ValueError, FileChanged) as exc:
        return None, [Problem(hand_path, field, str(exc))]
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        line, col = exc.position
        msg = _first_line(exc).split(":")[0]
        return None, [Problem(hand_path, field, f"URDF {path} does not parse: line {line}, column {col + 1}: {msg}")]
    if root.tag != "robot":
        return None, [Problem(hand_path, field, f"URDF {path} does not parse: the root element is <{root.tag}>, expected <robot>")]
    bad = _element_problems(root)
    if bad:
        return None, [Problem(hand_path, field, f"URDF {path}: {msg}") for msg in bad]
    import logging

    import yourdfpy

    logging.getLogger("yourdfpy").setLevel(logging.CRITICAL)  # its own error log would go to stderr
    source = io.BytesIO(data)
    source.name = str(path)  # lxml's base URL, as for the path
    try:  # as URDF.load(str(path)) does, the mesh folder is the file's
        urdf = yourdfpy.URDF.load(
            source, build_scene_graph=False, build_collision_scene_graph=False,
            load_meshes=False, load_collision_meshes=False, mesh_dir=os.path.dirname(str(path)),
        )
    except Exception as exc:  # yourdfpy raises many kinds on bad input
        return None, [Problem(hand_path, field, f"URDF {path} does not parse: {_first_line(exc)}")]
    problems = []
    for j in urdf.robot.joints:
        if j.parent not in urdf.link_map or j.child not in urdf.link_map:
            problems.append(Problem(hand_path, field, f"URDF {path}: joint {j.name!r} connects a link that does not exist ({j.parent!r} → {j.child!r})"))
    if not problems:
        problems = [Problem(hand_path, field, f"URDF {path}: {msg}") for msg in _tree_problems(
            [lk.name for lk in urdf.robot.links], [(j.name, j.parent, j.child) for j in urdf.robot.joints])]
    return (None if problems else urdf), problems


#: Joint types yourdfpy (and the URDF format) know; a finger takes the first three and ``fixed``.
_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
_MOVING = ("revolute", "continuous", "prismatic")
_SHAPES = ("box", "cylinder", "sphere", "mesh")


def _names(names: list[str], limit: int = 6) -> str:
    """``'a'``, ``'a' and 'b'``, ``'a', 'b' and 'c'`` (at most ``limit`` shown)."""
    shown = [repr(n) for n in names[:limit]]
    if len(names) > limit:
        return ", ".join(shown) + f" and {len(names) - limit} more"
    return shown[0] if len(shown) == 1 else ", ".join(shown[:-1]) + " and " + shown[-1]


def _parse(text: str, commas: bool = False) -> list[float] | None:
    """The numbers of an attribute as yourdfpy reads them (whitespace-separated; commas too where it allows them), or None."""
    try:
        return [float(t) for t in (text.replace(",", " ") if commas else text).split()]
    except ValueError:
        return None


def _vector_problem(text: str, counts: tuple[int, ...], kind: str = "finite", unit: str = "",
                    commas: bool = False) -> str | None:
    """What is wrong with the vector attribute ``text`` (None: nothing).

    ``kind`` is ``finite``, ``positive`` or ``non-zero finite`` (each value);
    ``counts`` the number of values allowed.
    """
    v = _parse(text, commas)
    count = " or ".join(map(str, counts))
    unit = f" {unit}" if unit else ""
    if v is None or len(v) not in counts or not all(np.isfinite(v)):
        return f"expected {count} {kind} numbers{unit}, got {text!r}"
    if (kind == "positive" and min(v) <= 0) or (kind == "non-zero finite" and 0.0 in v):
        return f"expected {count} {kind} numbers{unit}, got {text!r}"
    if max(map(abs, v)) > MAX_ABS_NUMBER:  # as a spec's numbers: products of a few stay finite
        return f"expected {count} {kind} numbers of magnitude at most {MAX_ABS_NUMBER:g}{unit}, got {text!r}"
    return None


def _scalar_problem(text: str, kind: str = "finite", unit: str = "") -> str | None:
    """What is wrong with the number attribute ``text``: ``kind`` is ``finite``, ``positive`` or ``non-negative``."""
    unit = f" {unit}" if unit else ""
    v = _parse(text)
    if v is None or len(v) != 1 or not np.isfinite(v[0]) or (kind == "positive" and v[0] <= 0) or (kind == "non-negative" and v[0] < 0):
        return f"expected a {kind} number{unit}, got {text!r}"
    if abs(v[0]) > MAX_ABS_NUMBER and kind != "non-negative":  # a mass or inertia is not a length: finite is enough
        return f"expected a {kind} number of magnitude at most {MAX_ABS_NUMBER:g}{unit}, got {text!r}"
    return None


def _limit_problem(text: str, open_side: float | None) -> str | None:
    """What is wrong with a ``<limit>`` attribute: not a number, NaN, or an infinity other than ``open_side``.

    A lower (upper) limit may be -inf (inf), the same as leaving it out;
    ``open_side`` None (an effort or velocity) lets either infinity be.
    """
    v = _parse(text)
    if v is not None and len(v) == 1 and (np.isfinite(v[0]) or (not np.isnan(v[0]) and open_side in (None, v[0]))):
        return None
    also = "" if open_side is None else f" (or {open_side:g})"
    return f"expected a number{also}, got {text!r}"


def _named(elements: list[ET.Element], kind: str, out: list[str]):
    """(name, element) of each named element; an unnamed one, or a name given twice, is a problem in ``out``."""
    seen: set[str] = set()
    for k, el in enumerate(elements):
        name = el.get("name")
        if name is None:
            out.append(f"{kind} number {k + 1} has no name")
            continue
        if name in seen:
            out.append(f"two {kind}s are named {name!r}; {kind} names must be unique")
        seen.add(name)
        yield name, el


def _element_problems(root: ET.Element) -> list[str]:
    """What is malformed in a ``<robot>`` element, one message per fault, before yourdfpy reads it.

    Walks the elements yourdfpy reads (``link`` and ``joint`` children of the
    root; the first ``origin``, ``axis``, ``limit``, ``mimic``, ``inertial``,
    ``geometry`` of each) with its defaults for absent attributes.
    """
    out: list[str] = []

    def attr(el: ET.Element, name: str, where: str, check) -> None:
        text = el.get(name)
        if text is not None:
            why = check(text)
            if why is not None:
                out.append(f"{where} {name}: {why}")

    def origin(el: ET.Element | None, where: str) -> None:
        o = None if el is None else el.find("origin")
        if o is not None:
            attr(o, "xyz", f"{where} origin", lambda t: _vector_problem(t, (3,), unit="[m]"))
            attr(o, "rpy", f"{where} origin", lambda t: _vector_problem(t, (3,), unit="[rad]"))

    def geometry(el: ET.Element, where: str, collision: bool) -> None:
        g = el.find("geometry")
        if g is None:
            out.append(f"{where} has no <geometry>")
            return
        shapes = list(g)
        if not shapes or shapes[0].tag not in _SHAPES:
            got = f"<{shapes[0].tag}>" if shapes else "none"
            out.append(f"{where} geometry: expected one of {', '.join(_SHAPES)}; got {got}")
            return
        if collision and len(shapes) > 1:  # yourdfpy would keep the first and drop the rest unsaid
            out.append(f"{where} geometry: expected one shape, got {' and '.join(s.tag for s in shapes)}")
            return
        shape = shapes[0]
        w = f"{where} {shape.tag}"
        kind = "positive" if collision else "finite"
        required = {"box": ("size",), "cylinder": ("radius", "length"), "sphere": ("radius",),
                    "mesh": ("filename",) if collision else ()}[shape.tag]
        for key in required:
            if shape.get(key) is None:
                out.append(f"{w} has no {key}")
        if shape.tag == "box":
            attr(shape, "size", w, lambda t: _vector_problem(t, (3,), kind, "[m]", commas=True))
        elif shape.tag == "mesh":
            # an empty scale is no scale (yourdfpy's reading); 1 value scales all axes; a negative one mirrors
            scale = shape.get("scale")
            if scale is not None and scale.replace(",", " ").split():
                attr(shape, "scale", w, lambda t: _vector_problem(t, (1, 3), "non-zero finite" if collision else "finite", commas=True))
        else:
            for key in ("radius", "length") if shape.tag == "cylinder" else ("radius",):
                attr(shape, key, w, lambda t: _scalar_problem(t, kind, "[m]"))

    if root.get("name") is None:
        out.append("the <robot> has no name")
    links = root.findall("link")
    if not links:
        out.append("the <robot> has no <link>")
    for name, lk in _named(links, "link", out):
        where = f"link {name!r}"
        inertial = lk.find("inertial")
        if inertial is not None:
            origin(inertial, f"{where} inertial")
            mass = inertial.find("mass")
            if mass is not None and mass.get("value") is not None:
                why = _scalar_problem(mass.get("value"), "non-negative", "[kg]")
                if why is not None:
                    out.append(f"{where} inertial mass: {why}")
            inertia = inertial.find("inertia")
            if inertia is not None:
                for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                    attr(inertia, key, f"{where} inertial inertia", lambda t: _scalar_problem(t, "finite", "[kg·m²]"))
        for tag in ("visual", "collision"):
            for i, el in enumerate(lk.findall(tag)):
                w = f"{where} {tag}[{i}]"
                origin(el, w)
                geometry(el, w, tag == "collision")
    for name, j in _named(root.findall("joint"), "joint", out):
        where = f"joint {name!r}"
        kind = j.get("type")
        if kind is None:
            out.append(f"{where} has no type (one of {', '.join(_JOINT_TYPES)})")
        elif kind not in _JOINT_TYPES:
            out.append(f"{where} type: expected one of {', '.join(_JOINT_TYPES)}; got {kind!r}")
        for end in ("parent", "child"):
            e = j.find(end)
            if e is None or e.get("link") is None:
                out.append(f'{where} has no {end} link (<{end} link="..."/>)')
        origin(j, where)
        axis = j.find("axis")
        if axis is not None and axis.get("xyz") is not None:
            n0 = len(out)
            attr(axis, "xyz", f"{where} axis", lambda t: _vector_problem(t, (3,)))
            if len(out) == n0 and kind in _MOVING and np.linalg.norm(_parse(axis.get("xyz"))) <= ZERO_NORMAL:
                out.append(f"{where} axis xyz: expected a non-zero 3-vector, got {axis.get('xyz')!r}")
        lim = j.find("limit")
        if lim is not None:
            n0 = len(out)
            attr(lim, "lower", f"{where} limit", lambda t: _limit_problem(t, -np.inf))
            attr(lim, "upper", f"{where} limit", lambda t: _limit_problem(t, np.inf))
            for key in ("effort", "velocity"):
                attr(lim, key, f"{where} limit", lambda t: _limit_problem(t, None))
            lo, hi = lim.get("lower"), lim.get("upper")
            if len(out) == n0 and kind in ("revolute", "prismatic") and lo is not None and hi is not None and float(lo) > float(hi):
                out.append(f"{where} has lower limit {float(lo):g} above upper limit {float(hi):g}")
        mimic = j.find("mimic")
        if mimic is not None:
            if mimic.get("joint") is None:
                out.append(f'{where} mimic has no joint (<mimic joint="..."/>)')
            for key in ("multiplier", "offset"):
                attr(mimic, key, f"{where} mimic", lambda t: _scalar_problem(t))
    return out


def _tree_problems(links: list[str], joints: list[tuple[str, str, str]]) -> list[str]:
    """Why the joints ``(name, parent, child)`` over ``links`` do not form one tree (empty: they do).

    Each link is the child of at most one joint, no chain of joints comes
    back to where it began, and one link (the root) is the child of none.
    """
    out = []
    parents: dict[str, list[str]] = {}
    children: dict[str, list[tuple[str, str]]] = {}
    order = {name: i for i, (name, _, _) in enumerate(joints)}
    for name, parent, child in joints:
        parents.setdefault(child, []).append(name)
        children.setdefault(parent, []).append((name, child))
    for link in links:
        js = parents.get(link, [])
        if len(js) > 1:
            count = "two" if len(js) == 2 else str(len(js))
            out.append(f"link {link!r} is the child of {count} joints, {_names(js)}; a URDF's joints must form a tree")
    loops: list[list[str]] = []
    found: set[frozenset[str]] = set()
    state: dict[str, int] = {}  # 1: on the path being walked, 2: done
    for start in links:  # depth first from each link, in file order: a joint back to a link on the path closes a loop
        if start in state:
            continue
        state[start] = 1
        stack = [iter(children.get(start, ()))]
        path, via = [start], []
        while stack:
            step = next(stack[-1], None)
            if step is None:
                stack.pop()
                state[path.pop()] = 2
                if via:
                    via.pop()
                continue
            joint, child = step
            if child not in state:
                state[child] = 1
                stack.append(iter(children.get(child, ())))
                path.append(child)
                via.append(joint)
            elif state[child] == 1:
                loop = via[path.index(child):] + [joint]
                if frozenset(loop) not in found:
                    found.add(frozenset(loop))
                    first = min(range(len(loop)), key=lambda i: order[loop[i]])
                    loops.append(loop[first:] + loop[:first])
    for loop in loops:
        out.append(f"the joints {' -> '.join(map(repr, loop + loop[:1]))} form a loop; a URDF's joints must form a tree")
    if not out:
        roots = [lk for lk in links if lk not in parents]
        if len(roots) > 1:
            out.append(f"links {_names(roots)} are the child of no joint; a URDF's joints must form a tree with one root link")
    return out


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
            if not np.isfinite(tau):  # an actuator's torque margin is reported: it must be a number
                bad("max_torque", f"joint {j.name!r} has an infinite effort limit in {path}; give max_torque for it")
                ok = False
                continue
        kind = JointType.PRISMATIC if j.type == "prismatic" else JointType.REVOLUTE
        xi = prismatic_twist(w) if kind is JointType.PRISMATIC else revolute_twist(w, T[:3, 3])
        try:
            joints.append(Joint(j.name, kind, xi, lo, hi, tau))
        except ValueError as exc:  # what read_urdf's checks left for Joint to refuse (its message names the joint)
            bad("tip_link", f"{exc} in {path}")
            ok = False
    if not ok:
        return None
    if not joints:
        bad("tip_link", f"no moving joint between {base!r} and {f.tip_link!r} in {path}")
        return None
    home = T @ pose(None, f.tip_offset)
    try:
        return Chain(tuple(joints), home)
    except ValueError as exc:
        bad("tip_link", f"the fingertip frame of {f.tip_link!r} in {path}: {exc}")
        return None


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
                   files: list[str], digests: dict[str, str] | None = None) -> tuple[CollisionBody | None, str | None]:
    """A CollisionBody of one URDF ``<geometry>`` (or the reason it cannot be one); a mesh file it reads is appended to ``files`` once.

    The mesh's digest goes into ``digests`` (:func:`_read_mesh`); a mesh
    that changed since another link read it raises :class:`FileChanged`.
    """
    try:
        return _geometry_body_of(geom, name, g, link, pad, urdf_path, files, digests)
    except ValueError as exc:  # what read_urdf's checks left for CollisionBody to refuse: its own words, located by the caller
        return None, str(exc)


def _read_mesh(path: Path, digests: dict[str, str] | None):
    """The collision mesh file ``path`` as an unprocessed trimesh, parsed from the bytes read once (their digest into ``digests``).

    As ``trimesh.load(path, force="mesh", process=False)`` reads it
    (:func:`graspcli.spec.meshes.parse_trimesh`); a file that cannot be read
    or parsed raises ValueError with the reason.
    """
    from graspcli.spec.meshes import parse_trimesh, read_file_bytes, record_digest

    data = read_file_bytes(path, ValueError)
    record_digest(digests, path, data, FileChanged)
    return parse_trimesh(data, path, ValueError)


def _geometry_body_of(geom, name: str, g: np.ndarray, link: int, pad: bool, urdf_path: Path,
                      files: list[str], digests: dict[str, str] | None = None) -> tuple[CollisionBody | None, str | None]:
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
        try:
            mesh = _read_mesh(found, digests)
        except ValueError as exc:  # unreadable, or trimesh cannot parse it: the reason in its words
            return None, str(exc)
        scale = geom.mesh.scale
        sc = np.ones(3) if scale is None else np.broadcast_to(np.asarray(scale, dtype=float), (3,))
        v = np.asarray(mesh.vertices, dtype=float) * sc
        faces = np.asarray(mesh.faces, dtype=np.int64)
        if not np.all(np.isfinite(v)):
            return None, f"mesh {str(found)!r} has non-finite vertices"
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
                digests: dict[str, str] | None = None,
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
    order visited, for the run record and ``--resume``, and the sha256 of
    the bytes each was parsed from to ``digests`` (under the same path); a
    mesh that two links read and that changed between the reads is a
    problem (:func:`graspcli.spec.meshes.changed_message`).
    """
    use_fingers = [True] * len(chains) if use_fingers is None else list(use_fingers)
    files = [] if files is None else files
    digests = {} if digests is None else digests  # a mesh read twice is compared with its first read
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
                where = "palm" if owner is None else wheres[owner[0]]
                try:
                    if owner is None:
                        body, why = _geometry_body(col.geometry, name, g, 0, False, path, files, digests)
                    else:
                        i, nj = owner
                        body, why = _geometry_body(col.geometry, name, g, nj, nj == chains[i].n, path, files, digests)
                except FileChanged as exc:  # read again, and not the bytes read first: the hand file cannot help
                    problems.append(Problem(hand_path, f"{where}.bodies", f"link {link!r} collision[{k}] in {path}: {exc}"))
                    continue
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
