"""Postural synergies: a posture set built from known components comes back from its principal components."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from graspcli.errors import SpecError
from graspcli.kinematics.synergies import fingertip_errors, principal_synergies
from graspcli.spec.hand import load_hand
from graspcli.spec.kinematics import read_postures
from hand_helpers import HANDS, ROOT

RNG = np.random.default_rng(1998)
HAND, _ = load_hand(HANDS / "anthropomorphic.yaml")
POSTURES = HANDS / "anthropomorphic-postures.csv"


def known_posture_set(n=16, N=36, sigmas=(0.6, 0.3, 0.1), noise=0.0):
    """N postures c̄ + E a with E (n, k) orthonormal and coefficients a of exactly the given spreads."""
    E, _ = np.linalg.qr(RNG.normal(size=(n, len(sigmas))))
    A = RNG.normal(size=(N, len(sigmas)))
    A -= A.mean(axis=0)
    A, _ = np.linalg.qr(A)  # orthonormal, centred columns: the coefficients are uncorrelated
    A *= np.array(sigmas) * np.sqrt(N - 1)
    mean = RNG.uniform(0.0, 1.0, n)
    return mean + A @ E.T + noise * RNG.normal(size=(N, n)), mean, E, np.array(sigmas) ** 2


def test_synergies_recover_known_components():
    C, mean, E, var = known_posture_set()
    syn = principal_synergies(C)
    np.testing.assert_allclose(syn.mean, mean, atol=1e-13)
    np.testing.assert_allclose(syn.variances[:3], var, rtol=1e-12)
    np.testing.assert_allclose(syn.variances[3:], 0.0, atol=1e-20)
    np.testing.assert_allclose(np.abs(syn.components[:, :3].T @ E), np.eye(3), atol=1e-12)  # each e_j = ±E_j
    np.testing.assert_allclose(syn.explained[:3], var / var.sum(), rtol=1e-12)
    assert syn.cumulative[2] == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(syn.project(C, 3), C, atol=1e-12)
    np.testing.assert_allclose(syn.coefficients(C, 3) @ syn.components[:, :3].T + syn.mean, C, atol=1e-12)
    for q in C[:5]:  # exact reconstruction: no fingertip moves
        assert np.max(fingertip_errors(HAND, q, syn.project(q, 3))) < 1e-12
    # fewer synergies leave the smallest component out: its variance is the mean squared residual
    r2 = syn.project(C, 2) - C
    assert np.sum(r2**2) / (C.shape[0] - 1) == pytest.approx(var[2], rel=1e-10)


def test_noise_spreads_over_the_other_components_and_signs_are_canonical():
    C, _, E, var = known_posture_set(noise=1e-3)
    syn = principal_synergies(C)
    assert 0.999 < syn.cumulative[2] < 1.0
    assert np.max(np.abs(np.abs(syn.components[:, :3].T @ E) - np.eye(3))) < 1e-2
    for j in range(syn.components.shape[1]):
        col = syn.components[:, j]
        assert col[np.argmax(np.abs(col))] > 0
    np.testing.assert_allclose(syn.components.T @ syn.components, np.eye(syn.components.shape[1]), atol=1e-12)


def test_fingertip_error_is_forward_kinematics():
    q = np.zeros(HAND.dof)
    q2 = q.copy()
    q2[HAND.joint_names.index("index_dip")] = 0.5
    e = fingertip_errors(HAND, q, q2)
    f = HAND.finger("index")
    o = HAND.joint_names.index("index_abd")
    want = np.linalg.norm(f.chain.forward(q[o:o + 4])[:3, 3] - f.chain.forward(q2[o:o + 4])[:3, 3])
    assert e[HAND.finger_names.index("index")] == pytest.approx(want) and want > 0.005
    assert np.count_nonzero(e) == 1


def test_the_shipped_posture_set_is_dominated_by_three_synergies():
    """The DEXMART slides: the first three eigenpostures account for > 96 % of the hand postures."""
    names, C = read_postures(POSTURES, HAND.joint_names)
    assert len(names) == C.shape[0] >= 30 and C.shape[1] == HAND.dof
    lim = np.vstack([f.chain.limits for f in HAND.fingers])
    assert np.all((C >= lim[:, 0]) & (C <= lim[:, 1]))
    assert principal_synergies(C).cumulative[2] > 0.96


@pytest.mark.slow
def test_the_posture_script_regenerates_the_shipped_file(tmp_path):
    out = tmp_path / "postures.csv"
    subprocess.run([sys.executable, str(ROOT / "scripts" / "make_postures.py"), str(out)], check=True, capture_output=True)
    assert out.read_bytes() == POSTURES.read_bytes()


def _csv(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "p.csv"
    p.write_text(text)
    return p


def test_posture_files_are_checked_line_by_line(tmp_path):
    joints = HAND.joint_names
    header = "posture," + ",".join(joints)
    row = lambda name, v=0.1: name + "," + ",".join([str(v)] * len(joints))  # noqa: E731
    cases = {
        header.replace("index_pip", "index_pp") + "\n" + row("a") + "\n" + row("b"): "did you mean 'index_pip'?",
        ",".join(joints[1:]) + "\n": "missing columns for joints thumb_rot",
        header + "\n" + row("a") + "\n" + row("a"): "line 3: posture name 'a' is used twice",
        header + "\n" + row("a") + "\n" + row("b").replace("0.1", "x", 1): "line 3: expected joint values [rad or m], got 'x'",
        header + "\n" + row("a") + "\nb,0.1\n": "line 3: expected 17 values, got 2",
        header + "\n" + row("a") + "\n": "expected at least two postures, got 1",
    }
    for text, msg in cases.items():
        with pytest.raises(SpecError) as err:
            read_postures(_csv(tmp_path, text), joints)
        assert msg in str(err.value), (msg, str(err.value))
    # without a 'posture' column, in another joint order: rows are named and reordered
    order = list(reversed(joints))
    names, C = read_postures(_csv(tmp_path, ",".join(order) + "\n" + ",".join(map(str, range(16))) + "\n" + ",".join(["1"] * 16)), joints)
    assert names == ("posture-1", "posture-2") and C[0, 0] == 15.0 and C[0, -1] == 0.0
