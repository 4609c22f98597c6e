"""The per-spec fast paths of spec loading give what the general paths give.

Contact frames in scalar arithmetic, the scalar screen before the exact
normal deviation, the YAML resolver's kept tags, plain decimal numbers built
directly and the nesting limit checked by the plain construction: each is
checked here against the general computation it stands in for.
"""
from __future__ import annotations

import random

import numpy as np
import pytest
import yaml

from graspcli.contact.frames import contact_frame, unit
from graspcli.contact.models import Contact
from graspcli.errors import SpecError
from graspcli.geometry.normals import inward_normal_deviation
from graspcli.geometry.primitives import Box, Cylinder, Sphere
from graspcli.spec import yamlio
from graspcli.spec.meshes import contact_normal_problems
from graspcli.tol import MAX_YAML_DEPTH, NORMAL_TOLERANCE_DEG


def _frame_by_numpy(normal: np.ndarray) -> np.ndarray:
    """The tangent rule written with np.linalg.norm and np.cross (the formulation the scalar one replaces)."""
    n = normal / np.linalg.norm(normal)
    e = np.zeros(3)
    e[int(np.argmin(np.abs(n)))] = 1.0
    c = np.cross(e, n)
    t1 = c / np.linalg.norm(c)
    return np.column_stack((t1, np.cross(n, t1), n))


def test_contact_frames_are_bit_for_bit_the_numpy_rule():
    rng = np.random.default_rng(7)
    normals = [*rng.normal(size=(4000, 3)), *np.round(rng.normal(size=(1000, 3)), 1), *(1e-6 * rng.normal(size=(500, 3))),
               *np.eye(3), *-np.eye(3), np.array([1.0, 1.0, 0.0]), np.array([-0.0, -0.0, -2.0]), np.array([1.0, -1.0, 1.0])]
    for n in normals:
        assert contact_frame(n).tobytes() == _frame_by_numpy(n).tobytes(), n
        assert unit(n).tobytes() == (n / np.linalg.norm(n)).tobytes()


@pytest.mark.parametrize("bad", [[0.0, 0.0, 0.0], [np.inf, 0.0, 1.0], [np.nan, 0.0, 1.0]])
def test_unit_still_refuses_zero_and_non_finite_vectors(bad):
    with pytest.raises(ValueError, match="expected a non-zero vector"):
        unit(bad)


def _exact_flags(body, contacts, feature_tol, tol):
    """Per contact, whether the exact deviation is beyond the tolerance (no screen)."""
    angles, _ = inward_normal_deviation(body, np.array([c.position for c in contacts]),
                                        np.array([c.normal for c in contacts]), feature_tol)
    return [bool(a > tol) for a in np.degrees(angles)]


def _tilted(n: np.ndarray, deg: float, rng: np.random.Generator) -> np.ndarray:
    """``n`` turned by ``deg`` about a random axis perpendicular to it."""
    a = np.cross(n, rng.normal(size=3))
    a /= np.linalg.norm(a)
    t = np.radians(deg)
    return np.cos(t) * n + np.sin(t) * np.cross(a, n)


@pytest.mark.parametrize("body", [Box((0.06, 0.04, 0.02)), Cylinder(0.03, 0.08), Sphere(0.05)])
def test_the_normal_screen_reports_exactly_what_the_exact_deviation_does(body):
    rng = np.random.default_rng(3)
    feature_tol = 1e-6
    tol = NORMAL_TOLERANCE_DEG
    points, inward = body.sample_surface(rng, 60) if hasattr(body, "sample_surface") else (None, None)
    if isinstance(body, Box):  # edges and corners too, where several faces meet
        h = np.asarray(body.half)
        points = np.vstack((points, h * np.array([1.0, 1.0, 0.3]), h * np.array([-1.0, 1.0, -1.0])))
        inward = np.vstack((inward, -np.array([1.0, 1.0, 0.0]) / np.sqrt(2), -np.array([-1.0, 1.0, -1.0]) / np.sqrt(3)))
    # angles around the tolerance, and flipped (outward) normals
    degs = [0.0, 5.0, tol - 1e-3, tol - 1e-7, tol, tol + 1e-7, tol + 1e-3, 60.0, 180.0]
    contacts = []
    for i, (p, n) in enumerate(zip(points, inward)):
        n = np.asarray(n, dtype=float)
        if np.linalg.norm(n) == 0:
            continue
        contacts.append(Contact(np.asarray(p, dtype=float), _tilted(n / np.linalg.norm(n), degs[i % len(degs)], rng)))
    flags = _exact_flags(body, contacts, feature_tol, tol)
    assert any(flags) and not all(flags)
    problems = contact_normal_problems(body, contacts, feature_tol, None, "s.yaml")
    assert [p.field for p in problems] == [f"contacts[{i}].normal" for i, f in enumerate(flags) if f]
    # and each contact on its own, where the screen may pass or refer all of them
    for i, c in enumerate(contacts):
        one = contact_normal_problems(body, [c], feature_tol, None, "s.yaml")
        assert bool(one) == flags[i]


def _safe(text: str):
    return yaml.load(text, Loader=yaml.SafeLoader)


def test_plain_numbers_and_kept_tags_give_the_safe_loaders_values():
    rng = random.Random(5)
    chars = "0123456789.-+eE_:xob"
    words = ["0", "-0", "+0", "00", "017", "0x1F", "0o17", "0b101", "1_000", "1:30", "190:20:30.15", "1.5", "-.5",
             "+.5e-3", "1.", "1.0e+5", "1e5", ".inf", "-.Inf", ".nan", "yes", "No", "~", "null", "2001-12-14", "=",
             "a", "-", "."]
    words += ["".join(rng.choice(chars) for _ in range(rng.randint(1, 9))) for _ in range(3000)]
    for w in words:
        text = f"k: {w}\nl: [{w}, {w}]\n"
        try:
            expected = _safe(text)
        except yaml.YAMLError:
            continue
        got = yamlio.parse_yaml(text)
        assert got == expected and [type(v) for v in got["l"]] == [type(v) for v in expected["l"]], w
        if isinstance(expected["k"], float) and expected["k"] != expected["k"]:
            continue
        assert repr(got["k"]) == repr(expected["k"]), w  # -0.0 and 0.0 apart


def test_a_plain_document_nested_past_the_limit_is_refused_with_the_limit_message():
    deep = "[" * (MAX_YAML_DEPTH + 1) + "1" + "]" * (MAX_YAML_DEPTH + 1)
    with pytest.raises(SpecError, match=f"nesting deeper than {MAX_YAML_DEPTH} levels"):
        yamlio.parse_yaml(deep, "d.yaml")
    at_limit = "[" * MAX_YAML_DEPTH + "1" + "]" * MAX_YAML_DEPTH
    assert yamlio.parse_yaml(at_limit) is not None
    # the same message when the document would also fail the plain construction (a duplicate key)
    with pytest.raises(SpecError, match=f"nesting deeper than {MAX_YAML_DEPTH} levels"):
        yamlio.parse_yaml("a: 1\na: 2\nb: " + deep, "d.yaml")
