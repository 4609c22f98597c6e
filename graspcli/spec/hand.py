"""Hand files (``hands/*.yaml``, contract §2.4): schema, validation, the Hand record.

Fingers are serial chains given either as product-of-exponentials joints in
the hand file (palm frame, θ = 0) or by a URDF that the hand file names
(``urdf:``), each finger then naming its ``base_link`` and ``tip_link``. A
URDF hand's ``<mimic>`` joints become couplings and its ``<collision>``
elements its bodies, except where the hand file gives ``palm.bodies`` or a
finger's ``bodies`` (those win, and the URDF's are not read for that owner).
Every problem comes back as one ``PATH: field.path: message`` line, the PATH
being the hand file's.

The grasp side (``hand:``, ``object_pose:`` and each contact's ``finger:`` and
``joints:``) is checked by :func:`hand_for_grasp`.
"""
from __future__ import annotations

import difflib
import os
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import StrictBool, ValidationError

from graspcli.contact.models import ContactModel
from graspcli.errors import Problem, SpecError, in_named_file
from graspcli.hands.bodies import CollisionBody
from graspcli.hands.chain import Chain, Joint, JointType
from graspcli.hands.model import Coupling, Finger, Hand
from graspcli.geometry.se3 import pose, prismatic_twist, revolute_twist, rpy_matrix
# the grasp side of a hand, re-exported: graspcli.spec.hand is where readers of hand files look for it
from graspcli.spec.hand_refs import IK, JointValues, PoseModel, finger_fallbacks, handless_problems  # noqa: F401
from graspcli.spec.records import HandGraspSpec
from graspcli.spec.schema import (Integer, ModelName, Mu, Name, NonNegative, Number, Positive, Strict, String, Vector,
                                  Vector3, choice, problems_from)
from graspcli.spec.schema import SchemaRef, built
from graspcli.spec.yamlio import file_problem, load_yaml_digest, parse_yaml, read_spec_bytes
from graspcli.tol import COUPLING_TOL, ZERO_NORMAL
from graspcli.typed import frozen

MODEL_NAMES = tuple(m.value for m in ContactModel)


class MimicModel(Strict):
    """``mimic:`` of a joint (a URDF coupling).

    Its value is ``multiplier`` [-] times the named ``joint``'s plus ``offset`` [rad or m]; problems at
    ``fingers[i].joints[j].mimic.<key>``.
    """

    joint: Name
    multiplier: Number = 1.0
    offset: Number = 0.0


class JointModel(Strict):
    """One joint of ``fingers[i].joints:``.

    ``name``, ``type`` (``revolute`` or ``prismatic``), ``axis`` and, for a revolute joint, a ``point`` on it
    [m] (palm frame at zero joint values), ``limits`` [rad or m], ``max_torque`` [N·m or N] and an optional
    ``mimic``; problems at ``fingers[i].joints[j].<key>``.
    """

    name: Name
    type: choice("revolute", "prismatic")
    axis: Vector3
    point: Vector3 | None = None
    limits: Vector | None = None
    max_torque: Positive
    mimic: MimicModel | None = None


class BodyModel(Strict):
    """A collision body of a finger or the palm.

    Exactly one of ``box`` full extents, ``capsule`` [radius, length] or ``sphere`` radius [m], its
    ``position`` [m] and ``rpy`` [rad] in the palm frame at zero joint values, ``link`` (how many of the
    finger's joints it moves with) and ``pad`` (it carries the fingertip); problems at
    ``fingers[i].bodies[j].<key>`` or ``palm.bodies[j].<key>``.
    """

    name: Name | None = None
    box: Vector | None = None
    capsule: Vector | None = None
    sphere: Positive | None = None
    position: Vector3 = (0.0, 0.0, 0.0)
    rpy: Vector3 = (0.0, 0.0, 0.0)
    link: Integer | None = None
    pad: StrictBool = False


class PalmModel(Strict):
    """``palm:`` of a hand.

    Its collision ``bodies`` and the ``approach`` direction in the palm frame; problems at ``palm.<key>``.
    """

    bodies: list[BodyModel] | None = None
    approach: Vector3 | None = None


class FingerModel(Strict):
    """One entry of ``fingers:``.

    Its ``joints`` and fingertip ``tip`` pose (or ``base_link``/``tip_link`` of the hand's URDF, with a
    ``tip_offset`` [m]), joint ``max_torque`` [N·m or N] (one value or per joint), fingertip ``radius`` [m]
    and ``max_force`` [N], contact ``model``, ``mu`` [-] and ``mu_torsion`` [m], collision ``bodies`` and the
    ``open`` joint values [rad or m]; problems at ``fingers[i].<key>``.
    """

    name: Name
    joints: list[JointModel] | None = None
    tip: PoseModel | None = None
    base_link: String | None = None
    tip_link: String | None = None
    tip_offset: Vector3 = (0.0, 0.0, 0.0)
    max_torque: Positive | dict[String, Positive] | None = None
    radius: NonNegative
    max_force: Positive
    model: ModelName = "point"
    mu: Mu = 0.5
    mu_torsion: NonNegative = 0.0
    bodies: list[BodyModel] | None = None
    open: Vector | None = None


class HandModel(Strict):
    """A whole hand file.

    An optional ``name``, a ``urdf`` (with its ``palm_link``) or explicit chains, the ``palm`` and the
    ``fingers``; problems at their field paths in the hand file (``fingers[1].joints[0].axis``).
    """

    schema_: SchemaRef = None
    name: Name | None = None
    urdf: String | None = None
    palm_link: String | None = None
    palm: PalmModel | None = None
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
        if na <= ZERO_NORMAL:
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


_SHAPE_SIZES = {"box": (3, "full extents [x, y, z] [m]"), "capsule": (2, "[radius, length] [m]")}


def _bodies(models: list[BodyModel] | None, where: str, path: str, problems: list[Problem],
            owner: str, joints: int | None, named: dict[str, str]) -> tuple[CollisionBody, ...]:
    """The collision bodies of the palm (``joints`` None) or of a finger with ``joints`` joints.

    ``named`` maps the body names already used in the hand to where; a body's
    default name is ``OWNER.bodies[j]``.
    """
    out = []
    for j, b in enumerate(models or []):
        w = f"{where}[{j}]"
        given = [k for k in ("box", "capsule", "sphere") if getattr(b, k) is not None]
        if len(given) != 1:
            found = "none" if not given else " and ".join(given)
            problems.append(Problem(path, w, f"expected exactly one shape of box, capsule, sphere; got {found}"))
            continue
        kind = given[0]
        size = getattr(b, kind)
        size = (size,) if kind == "sphere" else tuple(size)
        if kind in _SHAPE_SIZES:
            want, what = _SHAPE_SIZES[kind]
            if len(size) != want or any(v <= 0 for v in size):
                problems.append(Problem(path, f"{w}.{kind}", f"expected {what}: {want} positive numbers, got {list(size)}"))
                continue
        if joints is None:
            if b.link is not None:
                problems.append(Problem(path, f"{w}.link", "palm bodies are fixed to the palm; 'link' is for a finger's bodies"))
                continue
            if b.pad:
                problems.append(Problem(path, f"{w}.pad", "a pad carries a fingertip: it is a finger's body, not the palm's"))
                continue
            link = 0
        else:
            link = joints if b.link is None else b.link
            if not 0 <= link <= joints:
                problems.append(Problem(path, f"{w}.link", f"finger {owner!r} has {joints} joint{'s' if joints != 1 else ''}; "
                                        f"expected 0 (the palm) to {joints} (after its last joint), got {link}"))
                continue
        name = b.name or f"{owner}.bodies[{j}]"
        if name in named:
            problems.append(Problem(path, f"{w}.name", f"body name {name!r} is already used by {named[name]}"))
            continue
        named[name] = w
        g = pose(rpy_matrix(b.rpy), b.position)
        out.append(CollisionBody(name, kind, size, g, link, bool(b.pad)))
    return tuple(out)


def _opening(f: FingerModel, chain: Chain, where: str, path: str, problems: list[Problem]):
    """A finger's pre-grasp opening (``open:``), checked against its chain; None when not given."""
    if f.open is None:
        return None
    q = np.array(f.open)
    if q.size != chain.n:
        problems.append(Problem(path, f"{where}.open", f"finger {f.name!r} has {chain.n} joint{'s' if chain.n != 1 else ''} "
                                f"({', '.join(chain.names)}), got {q.size} values"))
        return None
    lim = chain.limits
    out = [n for n, v, (lo, hi) in zip(chain.names, q, lim) if not lo <= v <= hi]
    if out:
        problems.append(Problem(path, f"{where}.open", f"expected values within the joint limits; {', '.join(map(repr, out))} outside {lim.tolist()}"))
        return None
    return frozen(q)


def build_hand(model: HandModel, path: str, digests: dict[str, str] | None = None) -> tuple[Hand, list[str]]:
    """The Hand record of a validated hand model, and the files it depends on (its URDF, then the collision meshes read from it).

    Each file is read once and the hand built from those bytes; ``digests``,
    when given, gets the sha256 of the bytes of each file listed, under its
    path there (:func:`graspcli.spec.urdf.read_urdf`, :func:`graspcli.spec.urdf.urdf_bodies`).
    """
    problems: list[Problem] = []
    files: list[str] = []
    digests = {} if digests is None else digests
    base = Path(path).parent
    chains: list[Chain | None]
    couplings: tuple = ()
    urdf_palm: tuple[CollisionBody, ...] | None = None  # bodies from the URDF's <collision>, where the hand file gives none
    urdf_fingers: list = [None] * len(model.fingers)
    palm = model.palm or built(PalmModel)()
    if model.urdf is not None:
        from graspcli.spec.urdf import UrdfFinger, read_urdf, urdf_bodies, urdf_chains, urdf_couplings

        upath = base / model.urdf
        urdf, problems_u = read_urdf(upath, path, digests=digests)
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
            wheres = [w.where for w in wanted]
            if not problems:
                couplings = urdf_couplings(urdf, upath, path, chains, wheres, problems)
            if not problems:
                use_fingers = [f.bodies is None for f in model.fingers]
                pb, fb = urdf_bodies(urdf, upath, path, model.palm_link, chains, wheres, problems,
                                     use_palm=palm.bodies is None, use_fingers=use_fingers, files=files,
                                     digests=digests)
                urdf_palm = pb if palm.bodies is None else None
                urdf_fingers = [b if u else None for b, u in zip(fb, use_fingers)]
    else:
        if model.palm_link is not None:
            problems.append(Problem(path, "palm_link", "a palm link is named only when the hand has a 'urdf'"))
        chains = [_poe_chain(f, f"fingers[{i}]", path, problems) for i, f in enumerate(model.fingers)]
        if not problems:
            couplings = _poe_couplings(model, chains, path, problems)

    named: dict[str, str] = {}  # body name → where it is defined
    palm_bodies = _bodies(palm.bodies, "palm.bodies", path, problems, "palm", None, named)
    if urdf_palm is not None:  # the hand file's bodies win where given
        palm_bodies = urdf_palm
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
            bodies = _bodies(f.bodies, f"{where}.bodies", path, problems, f.name, chain.n, named)
            if urdf_fingers[i] is not None:
                bodies = urdf_fingers[i]
            opening = _opening(f, chain, where, path, problems)
            fingers.append(Finger(f.name, chain, f.radius, f.max_force, mdl, f.mu, f.mu_torsion, bodies, opening))
    if not problems:
        owner: dict[str, str] = {}
        for f in fingers:
            for j in f.joint_names:
                if j in owner:
                    problems.append(Problem(path, "fingers", f"joint name {j!r} is used by fingers {owner[j]!r} and {f.name!r}"))
                owner.setdefault(j, f.name)
    approach = None
    if palm.approach is not None:
        if np.linalg.norm(palm.approach) <= ZERO_NORMAL:
            problems.append(Problem(path, "palm.approach", f"expected a non-zero 3-vector, got {list(palm.approach)}"))
        else:
            approach = frozen(np.array(palm.approach))
    if not model.fingers:
        problems.append(Problem(path, "fingers", "expected at least one finger"))
    if problems:
        raise SpecError(problems)
    try:
        hand = Hand(model.name or Path(path).stem, tuple(fingers), palm_bodies, approach, couplings)
    except ValueError as exc:  # coupled joints whose limits leave their master no value
        raise SpecError([Problem(path, "fingers", str(exc))]) from None
    return hand, files


def load_hand(path: str | Path, digests: dict[str, str] | None = None) -> tuple[Hand, list[str]]:
    """Read and validate a hand file: the Hand record and the files it names (its URDF and the URDF's collision meshes).

    ``digests``, when given, gets the sha256 of the bytes the hand was built
    from: the hand file's under ``str(path)``, each file named's under its
    path in the list (:func:`build_hand`). These, not the files' digests
    after the load, are what the run record keeps.

    Raises
    ------
    SpecError
        One problem per line, located in the hand file.
    """
    p = str(path)
    raw, sha = load_yaml_digest(path)
    if digests is not None:
        digests[p] = sha
    try:
        model = HandModel.model_validate(raw)
    except ValidationError as exc:
        raise SpecError(problems_from(exc, HandModel, p)) from None
    return build_hand(model, p, digests)


#: Top-level keys of a spec (grasp, legged, cable, kinematics) that a hand file never has.
_SPEC_KEYS = ("system", "contacts", "sampling", "object", "feet", "cables", "platform", "body", "task", "forces")


def wrong_hand_file(hp: Path) -> str | None:
    """Why the file a spec's ``hand:`` names is not a hand file at all (a URDF, a spec), or None.

    Asked only once the file has failed to load as a hand file, so that the line blames the spec
    that named it, not the file for not being what it never meant to be.
    """
    try:
        data = read_spec_bytes(hp)
    except (OSError, SpecError):
        return None
    if hp.suffix.lower() in (".urdf", ".xacro") or data[:512].lstrip(b"\xef\xbb\xbf \t\r\n").startswith(b"<"):
        return f"{hp} is a URDF; name a hand file (which may point at it with urdf:)"
    try:
        raw = parse_yaml(data.decode("utf-8-sig"), str(hp))
    except (SpecError, UnicodeDecodeError):
        return None
    if isinstance(raw, dict) and "fingers" not in raw and any(k in raw for k in _SPEC_KEYS):
        return f"{hp} is a spec, not a hand file (a hand file has fingers:)"
    return None


def hand_file_problems(exc: SpecError, hp: Path, path: str) -> list[Problem]:
    """The lines of a hand file ``hp`` that failed to load for the spec ``path`` that names it.

    One line on the spec when the file is no hand file at all (:func:`wrong_hand_file`), else the
    file's own problems, each ending with the spec (:func:`graspcli.errors.in_named_file`).
    """
    wrong = wrong_hand_file(hp)
    if wrong:
        return [Problem(path, "hand", wrong)]
    return in_named_file(exc.with_path(str(hp)).problems, path, "the hand file")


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


def hand_for_grasp(model: Any, base: Path, path: str,
                   problems: list[Problem]) -> tuple[HandGraspSpec | None, list[tuple[str, str]]]:
    """Check the hand side of a grasp spec; returns the record (None on problems) and files.

    ``model`` is the validated GraspModel. Problems in the hand file are
    reported with the hand file's path; problems in the spec with ``path``.
    The files are ``(path, sha256)`` for the run record: the hand file (as
    ``base / model.hand``), then its URDF and the URDF's collision meshes,
    each with the digest of the bytes the hand was built from.
    """
    contacts = model.contacts or []
    if model.hand is None:
        handless_problems(model, path, problems)
        return None, []
    hp = Path(os.path.normpath(base / model.hand))
    why = file_problem(hp)
    if why is not None:
        problems.append(Problem(path, "hand", f"hand file {why}: {hp}"))
        return None, []
    digests: dict[str, str] = {}
    try:
        hand, names = load_hand(hp, digests)
    except SpecError as exc:
        problems.extend(hand_file_problems(exc, hp, path))
        return None, []
    files = [(str(base / model.hand), digests[str(hp)]), *((f, digests[f]) for f in names)]
    n0 = len(problems)
    if model.planar:
        problems.append(Problem(path, "hand", "a hand needs a spatial spec (planar: false)"))
    if model.sampling is not None and model.contacts is None:
        _check_gripper(model, hand, str(hp), path, problems)
        if len(problems) > n0:
            return None, files
        fingers = hand.finger_names
        return HandGraspSpec(str(hp), hand, frozen(np.eye(4)), fingers, (None,) * len(fingers)), files
    if model.contacts is None:
        problems.append(Problem(path, "hand", "a hand needs explicit contacts, each with 'finger:', or a 'sampling:' section "
                                "(synthesis with a hand is not supported)"))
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
    if len(problems) == n0 and hand.couplings:
        given = {}
        for i, (fname, q) in enumerate(zip(fingers, joints)):
            if q is not None:
                for n, v in zip(hand.finger(fname).joint_names, q):
                    given[n] = (i, float(v))
        _check_couplings(hand, given, lambda i: f"contacts[{i}].joints", path, problems)
    if len(problems) > n0:
        return None, files
    g_po = pose_matrix(model.object_pose)
    return HandGraspSpec(str(hp), hand, frozen(g_po), tuple(fingers), tuple(joints)), files


def _check_gripper(model: Any, hand: Hand, hand_path: str, path: str, problems: list[Problem]) -> None:
    """What sampling with a hand needs: a two-finger hand with alike fingertips and a defined opening."""
    from graspcli.hands.gripper import GripperError, gripper

    n = len(hand.fingers)
    if n != 2:
        problems.append(Problem(path, "hand", f"sampling with a hand supports two-finger hands (grippers) only; hand {hand.name!r} has "
                                f"{n} finger{'s' if n != 1 else ''} ({', '.join(hand.finger_names)}): give explicit contacts with 'finger:' instead"))
        return
    s = model.sampling
    if s.fingers != 2:
        problems.append(Problem(path, "sampling.fingers", f"a two-finger hand makes 2 contacts; got {s.fingers}"))
    if model.object_pose is not None:
        problems.append(Problem(path, "object_pose", "with sampling, the object's pose in the palm frame comes from each sampled grasp: remove object_pose"))
    f0, f1 = hand.fingers
    alike = (f0.radius, f0.model, f0.mu, f0.mu_torsion) == (f1.radius, f1.model, f1.mu, f1.mu_torsion)
    if not alike:
        problems.append(Problem(path, "hand", f"sampling with hand {hand.name!r} needs both fingers alike (radius, model, mu, "
                                f"mu_torsion); {f0.name!r} has ({f0.radius:g}, {f0.model.value}, {f0.mu:g}, {f0.mu_torsion:g}), "
                                f"{f1.name!r} ({f1.radius:g}, {f1.model.value}, {f1.mu:g}, {f1.mu_torsion:g})"))
    elif "finger_radius" in s.model_fields_set and s.finger_radius != f0.radius:
        problems.append(Problem(path, "sampling.finger_radius", f"the fingertip radius comes from hand {hand.name!r} "
                                f"({f0.radius:g} m); got {s.finger_radius:g}: remove finger_radius"))
    n0 = len(problems)
    if hand.couplings:
        given = {n: (i, float(v)) for i, f in enumerate(hand.fingers) if f.open_joints is not None
                 for n, v in zip(f.joint_names, f.open_joints)}
        _check_couplings(hand, given, lambda i: f"fingers[{i}].open", hand_path, problems)
    for i, f in enumerate(hand.fingers):
        try:
            f.pregrasp()
        except ValueError as exc:
            problems.append(Problem(hand_path, f"fingers[{i}].open", f"sampling needs the open finger: {exc}; give open: [joint values]"))
    if len(problems) == n0:
        try:
            gripper(hand)
        except GripperError as exc:
            problems.append(Problem(hand_path, exc.field, str(exc)))


def _check_couplings(hand: Hand, given: dict[str, tuple[int, float]], where, path: str, problems: list[Problem]) -> None:
    """Given joint values (name → (index, value)) must keep every coupled joint on its map.

    Checked where both a coupled joint and its master are given; ``where(i)``
    is the field path of the values with index i.
    """
    for c in hand.couplings:
        if c.joint in given and c.master in given:
            i, v = given[c.joint]
            want = c.multiplier * given[c.master][1] + c.offset
            if abs(v - want) > COUPLING_TOL:
                problems.append(Problem(path, where(i), f"joint {c.joint!r} mimics {c.master!r} "
                                        f"({c.joint} = {c.multiplier:g}·{c.master} + {c.offset:g}): expected {want:.6g}, got {v:.6g}"))


def _poe_couplings(model: HandModel, chains: list[Chain | None], path: str, problems: list[Problem]) -> tuple[Coupling, ...]:
    """Couplings of the hand file's ``joints[j].mimic``, chains resolved to the actuated joint (as for URDF)."""
    mimic: dict[str, tuple[str, MimicModel]] = {}
    limits: dict[str, tuple[float, float]] = {}
    for i, (f, chain) in enumerate(zip(model.fingers, chains)):
        for j, jm in enumerate(f.joints or []):
            if jm.mimic is not None:
                mimic[jm.name] = (f"fingers[{i}].joints[{j}].mimic", jm.mimic)
        if chain is not None:
            limits.update({jt.name: (jt.lower, jt.upper) for jt in chain.joints})
    out = []
    for name, (where, mm) in mimic.items():
        m, o, cur, seen = 1.0, 0.0, name, {name}
        ok = True
        while cur in mimic:
            nxt = mimic[cur][1]
            m, o = m * nxt.multiplier, m * nxt.offset + o
            if nxt.joint not in limits:
                problems.append(Problem(path, f"{where}.joint", f"joint {cur!r} mimics {nxt.joint!r}, which is on no finger of the hand"))
                ok = False
                break
            if nxt.joint in seen:
                problems.append(Problem(path, f"{where}.joint", f"joint {name!r}: its mimic joints form a loop through {nxt.joint!r}"))
                ok = False
                break
            seen.add(nxt.joint)
            cur = nxt.joint
        if not ok:
            continue
        if m == 0.0 and not limits[name][0] <= o <= limits[name][1]:
            problems.append(Problem(path, f"{where}.multiplier", f"joint {name!r} is held at {o:g} by its mimic multiplier 0, "
                                    f"outside its limits [{limits[name][0]:g}, {limits[name][1]:g}]"))
            continue
        out.append(Coupling(name, cur, m, o))
    return tuple(out)
