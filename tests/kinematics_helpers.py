"""Grasps with rolling fingertips built from the shipped hands, for the kinematics tests."""
from __future__ import annotations

import numpy as np

from graspcli.contact.models import Contact
from graspcli.geometry.surface import SphereChart, box_face_chart, right_handed
from graspcli.hands.placement import place
from graspcli.kinematics.rolling_grasp import start_state
from graspcli.spec.hand import load_hand
from hand_helpers import HANDS

BALL = 0.035


def _start(hand_file: str, names, charts, points, pose, model, mu, mut, limits):
    hand, _ = load_hand(HANDS / hand_file)
    fingers = [hand.finger(n) for n in names]
    ao = np.array([c.coordinates(p)[0] for c, p in zip(charts, points)])
    thetas = []
    for i, (f, c, uv) in enumerate(zip(fingers, charts, ao)):
        g = c.geometry(uv)
        pl = place(i, Contact(g.point[0], g.inward_normal[0], model, mu, mut), f, pose, seed=i)
        assert pl.reached, (f.name, pl.residual)
        thetas.append(pl.theta)
    n = sum(f.chain.n for f in fingers)
    return start_state(fingers, charts, ao, thetas, pose, models=[(model, mu, mut)] * len(fingers),
                       reference_point=np.zeros(3), torque_length=BALL,
                       speed_limits=None if limits is None else np.full(n, float(limits)))


def ball_grasp(model: str = "point", limits: float | None = None, angles=(0.0, 2 * np.pi / 3, -2 * np.pi / 3)):
    """The three-finger hand holding a ball of radius 3.5 cm at 10 cm above the palm."""
    chart = right_handed(SphereChart(BALL))
    pose = np.eye(4)
    pose[:3, 3] = [0.0, 0.0, 0.1]
    points = [BALL * np.array([np.cos(a), np.sin(a), 0.0]) for a in angles]
    return _start("three-finger.yaml", ("F1", "F2", "F3"), [chart] * 3, points, pose, model, 0.7, 0.005, limits)


def scara_box(model: str = "soft", limits: float | None = None):
    """MLS §5.4: the two SCARA fingers on opposite faces of the 4 × 6 × 4 cm box."""
    ext = (0.04, 0.06, 0.04)
    points = [np.array([0.0, -0.03, 0.0]), np.array([0.0, 0.03, 0.0])]
    pose = np.eye(4)
    pose[:3, 3] = [0.0, 0.0, 0.1]
    charts = [box_face_chart(ext, p) for p in points]
    return _start("mls-scara.yaml", ("left", "right"), charts, points, pose, model, 0.6, 0.01, limits)
