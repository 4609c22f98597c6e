"""Hand files (``hands/*.yaml``, contract §2.4): schema, validation, the Hand record.

Fingers are serial chains given either as product-of-exponentials joints in
the hand file (palm frame, θ = 0) or by a URDF that the hand file names
(``urdf:``), each finger then naming its ``base_link`` and ``tip_link``.
Every problem comes back as one ``PATH: field.path: message`` line, the PATH
being the hand file's.

The grasp side (``hand:``, ``object_pose:`` and each contact's ``finger:`` and
``joints:``) is checked by :func:`hand_for_grasp`.
"""
from __future__ import annotations

import difflib
import os
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import BeforeValidator, ValidationError

from graspcli.contact.models import ContactModel
from graspcli.errors import Problem, SpecError
from graspcli.hands.chain import Chain, Joint, JointType
from graspcli.hands.model import Finger, Hand
from graspcli.hands.se3 import pose, prismatic_twist, revolute_twist, rpy_matrix
from graspcli.spec.records import HandGraspSpec
from graspcli.spec.schema import Name, NonNegative, Positive, Strict, String, Vector, Vector3, choice, problems_from
from graspcli.spec.yamlio import load_yaml
from graspcli.typed import frozen

MODEL_NAMES = tuple(m.value for m in ContactModel)
IK = "ik"


def _joint_values(v: Any):
    if isinstance(v, str):
        if v == IK:
            return IK
        raise ValueError(f"expected a list of joint values or 'ik', got {v!r}")
    if not isinstance(v, (list, tuple)) or not v:
        raise ValueError(f"expected a list of joint values [rad or m] or 'ik', got {v!r}")
    if not all(isinstance(x, (int, float)) and not isinstance(x, bool) and np.isfinite(x) for x in v):
        raise ValueError(f"expected finite joint values [rad or m], got {list(v)!r}")
    return tuple(float(x) for x in v)


#: ``joints:`` of a grasp contact: joint values [rad or m] in the finger's order, or ``ik``.
JointValues = Annotated[Any, BeforeValidator(_joint_values)]


class PoseModel(Strict):
    position: Vector3 = (0.0, 0.0, 0.0)
    rpy: Vector3 = (0.0, 0.0, 0.0)


class JointModel(Strict):
    name: Name
    type: choice("revolute", "prismatic")
    axis: Vector3
    point: Vector3 | None = None
    limits: Vector | None = None
    max_torque: Positive


class FingerModel(Strict):
    name: Name
    joints: list[JointModel] | None = None
    tip: PoseModel | None = None
    base_link: String | None = None
    tip_link: String | None = None
    tip_offset: Vector3 = (0.0, 0.0, 0.0)
    max_torque: Positive | dict[String, Positive] | None = None
    radius: NonNegative
    max_force: Positive
    model: choice(*MODEL_NAMES) = "point"
    mu: Positive = 0.5
    mu_torsion: NonNegative = 0.0


class HandModel(Strict):
    name: Name | None = None
    urdf: String | None = None
    palm_link: String | None = None
    fingers: list[FingerModel]


def pose_matrix(p: PoseModel | None) -> np.ndarray:
    """The (4, 4) pose of a ``{position, rpy}`` mapping (identity when absent)."""
    if p is None:
        return np.eye(4)
    return pose(rpy_matrix(p.rpy), p.position)


def _poe_chain(f: FingerModel, where: str, path: str, problems: list[Problem]) -> Chain | None:
    ok = True
    if f.joints is None or not f.joints:
        problems.append(Problem(path, f"{where}.joints", "expected at least one joint (or give the hand a 'urdf' and this finger a 'tip_link')"))
        return None
    if f.tip is None:
        problems.append(Problem(path, f"{where}.tip", "required key is missing: the fingertip frame {position, rpy} at zero joint values"))
        ok = False
    for key in ("base_link", "tip_link"):
        if getattr(f, key) is not None:
            problems.append(Problem(path, f"{where}.{key}", "links are named only when the hand has a 'urdf'"))
            ok = False
    if f.max_torque is not None:
        problems.append(Problem(path, f"{where}.max_torque", "give max_torque per joint (joints[j].max_torque) when the hand has no URDF"))
        ok = False
    joints = []
    for j, jm in enumerate(f.joints):
        jw = f"{where}.joints[{j}]"
        axis = np.array(jm.axis)
        na = float(np.linalg.norm(axis))
        if na <= 1e-12:
            problems.append(Problem(path, f"{jw}.axis", f"expected a non-zero 3-vector, got {list(jm.axis)}"))
            ok = False
            continue
        axis = axis / na
        if jm.type == "revolute":
            if jm.point is None:
                problems.append(Problem(path, f"{jw}.point", "required for a revolute joint: a point on its axis [m], palm frame"))
                ok = False
                continue
            xi = revolute_twist(axis, jm.point)
        else:
            if jm.point is not None:
                problems.append(Problem(path, f"{jw}.point", "a prismatic joint has no point: it slides along its axis"))
                ok = False
                continue
            xi = prismatic_twist(axis)
        lo, hi = -np.inf, np.inf
        if jm.limits is not None:
            if len(jm.limits) != 2 or jm.limits[0] >= jm.limits[1]:
                problems.append(Problem(path, f"{jw}.limits", f"expected [lower, upper] with lower < upper, got {list(jm.limits)}"))
                ok = False
                continue
            lo, hi = jm.limits
        joints.append(Joint(jm.name, JointType(jm.type), xi, lo, hi, jm.max_torque))
    if not ok:
        return None
    return Chain(tuple(joints), pose_matrix(f.tip))


def build_hand(model: HandModel, path: str) -> tuple[Hand, list[str]]:
    """The Hand record of a validated hand model, and the files it depends on."""
    problems: list[Problem] = []
    files: list[str] = []
    base = Path(path).parent
    chains: list[Chain | None]
    if model.urdf is not None:
        from graspcli.spec.urdf import UrdfFinger, read_urdf, urdf_chains

        upath = base / model.urdf
        urdf, problems_u = read_urdf(upath, path)
        problems.extend(problems_u)
        files.append(str(upath))
        chains = [None] * len(model.fingers)
        wanted = []
        for i, f in enumerate(model.fingers):
            where = f"fingers[{i}]"
            if f.joints is not None or f.tip is not None:
                key = "joints" if f.joints is not None else "tip"
                problems.append(Problem(path, f"{where}.{key}", "a hand with a 'urdf' takes its joints from the URDF: give base_link and tip_link"))
            if f.tip_link is None:
                problems.append(Problem(path, f"{where}.tip_link", "required key is missing: the URDF link of the fingertip"))
            wanted.append(UrdfFinger(where, f.base_link, f.tip_link or "", f.tip_offset, f.max_torque))
        if urdf is not None and not problems:
            chains, problems_c = urdf_chains(urdf, upath, path, model.palm_link, wanted)
            problems.extend(problems_c)
    else:
        if model.palm_link is not None:
            problems.append(Problem(path, "palm_link", "a palm link is named only when the hand has a 'urdf'"))
        chains = [_poe_chain(f, f"fingers[{i}]", path, problems) for i, f in enumerate(model.fingers)]

    seen: dict[str, str] = {}
    fingers: list[Finger] = []
    for i, (f, chain) in enumerate(zip(model.fingers, chains)):
        where = f"fingers[{i}]"
        if f.name in seen:
            problems.append(Problem(path, f"{where}.name", f"finger name {f.name!r} is already used by {seen[f.name]}"))
        seen.setdefault(f.name, where)
        mdl = ContactModel(f.model)
        if mdl.has_torsion and f.mu_torsion <= 0:
            problems.append(Problem(path, f"{where}.mu_torsion", f"expected a positive length for model {mdl.value!r}, got {f.mu_torsion:g}"))
            continue
        if chain is not None:
            fingers.append(Finger(f.name, chain, f.radius, f.max_force, mdl, f.mu, f.mu_torsion))
    if not problems:
        owner: dict[str, str] = {}
        for f in fingers:
            for j in f.joint_names:
                if j in owner:
                    problems.append(Problem(path, "fingers", f"joint name {j!r} is used by fingers {owner[j]!r} and {f.name!r}"))
                owner.setdefault(j, f.name)
    if not model.fingers:
        problems.append(Problem(path, "fingers", "expected at least one finger"))
    if problems:
        raise SpecError(problems)
    return Hand(model.name or Path(path).stem, tuple(fingers)), files


def load_hand(path: str | Path) -> tuple[Hand, list[str]]:
    """Read and validate a hand file: the Hand record and the files it names (its URDF).

    Raises
    ------
    SpecError
        One problem per line, located in the hand file.
    """
    p = str(path)
    raw = load_yaml(path)
    try:
        model = HandModel.model_validate(raw)
    except ValidationError as exc:
        raise SpecError(problems_from(exc, HandModel, p)) from None
    return build_hand(model, p)


def finger_fallbacks(hand: Hand | None, finger: str | None) -> dict:
    """The contact properties a contact made by ``finger`` takes unless it sets them."""
    if hand is None or finger is None or finger not in hand.finger_names:
        return {}
    f = hand.finger(finger)
    return {"model": f.model.value, "mu": f.mu, "mu_torsion": f.mu_torsion}


def contact_finger(hand: Hand, name: str, index: int, used: dict[str, int], path: str,
                   problems: list[Problem]) -> Finger | None:
    """The finger ``contacts[index].finger`` names, or None after a problem.

    ``used`` maps the fingers already given a contact to its index: a finger
    makes one contact.
    """
    where = f"contacts[{index}].finger"
    if name not in hand.finger_names:
        near = difflib.get_close_matches(name, hand.finger_names, n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else f"; the hand has {', '.join(map(repr, hand.finger_names))}"
        problems.append(Problem(path, where, f"hand {hand.name!r} has no finger {name!r}{hint}"))
        return None
    if name in used:
        problems.append(Problem(path, where, f"finger {name!r} already makes contacts[{used[name]}]; a finger makes one contact"))
        return None
    used[name] = index
    return hand.finger(name)


def hand_for_grasp(model: Any, base: Path, path: str, problems: list[Problem]) -> tuple[HandGraspSpec | None, list[str]]:
    """Check the hand side of a grasp spec; returns the record (None on problems) and files.

    ``model`` is the validated GraspModel. Problems in the hand file are
    reported with the hand file's path; problems in the spec with ``path``.
    """
    contacts = model.contacts or []
    if model.hand is None:
        for i, c in enumerate(contacts):
            for key in ("finger", "joints"):
                if getattr(c, key) is not None:
                    problems.append(Problem(path, f"contacts[{i}].{key}", "names a finger but the spec names no hand (set 'hand:')"))
        if model.object_pose is not None:
            problems.append(Problem(path, "object_pose", "the object's pose in the palm frame needs a hand (set 'hand:')"))
        return None, []
    hp = Path(os.path.normpath(base / model.hand))
    if not hp.is_file():
        problems.append(Problem(path, "hand", f"hand file not found: {hp}"))
        return None, []
    try:
        hand, files = load_hand(hp)
    except SpecError as exc:
        problems.extend(exc.with_path(str(hp)).problems)
        return None, []
    n0 = len(problems)
    if model.planar:
        problems.append(Problem(path, "hand", "a hand needs a spatial spec (planar: false)"))
    if model.contacts is None:
        problems.append(Problem(path, "hand", "a hand needs explicit contacts, each with 'finger:' (sampling with a hand is not supported)"))
    used: dict[str, int] = {}
    fingers, joints = [], []
    for i, c in enumerate(contacts):
        where = f"contacts[{i}]"
        if c.finger is None:
            problems.append(Problem(path, f"{where}.finger", f"required when the spec names a hand; one of {', '.join(map(repr, hand.finger_names))}"))
            continue
        f = contact_finger(hand, c.finger, i, used, path, problems)
        if f is None:
            continue
        q = c.joints if c.joints is not None else IK
        if q != IK and len(q) != f.chain.n:
            problems.append(Problem(path, f"{where}.joints", f"finger {f.name!r} has {f.chain.n} joints ({', '.join(f.joint_names)}), got {len(q)} values"))
            continue
        fingers.append(c.finger)
        joints.append(None if q == IK else frozen(np.array(q)))
    if len(problems) > n0:
        return None, files
    g_po = pose_matrix(model.object_pose)
    return HandGraspSpec(str(hp), hand, frozen(g_po), tuple(fingers), tuple(joints)), files
