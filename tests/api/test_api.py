"""The Python API: the same reports as the command line, and array-level functions checked against the spec path."""
from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import graspcli
from graspcli.cli.app import app
from graspcli.errors import SolverError, SpecError

from conftest import ROOT, SPECS, random_rotation

runner = CliRunner()
#: shipped specs with explicit contacts: point (3-D), soft (3-D), point (planar)
EXPLICIT = ["cube-four-point", "mls-soft-box", "planar-disk-three-point"]
RTOL = 1e-10  # reports round to 12 significant digits (graspcli.report.jsonfmt)


def test_import_is_light_and_names_are_lazy():
    code = ("import sys, graspcli\nassert 'numpy' not in sys.modules, 'numpy at import'\n"
            "assert 'analyze' in dir(graspcli)\ngraspcli.epsilon\nprint('numpy' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "True"
    with pytest.raises(AttributeError, match="no attribute 'analyse'"):
        graspcli.analyse  # noqa: B018
    assert set(graspcli.__all__) >= {"load_spec", "analyze", "optimize", "force_closure", "epsilon", "solve_forces"}


@pytest.fixture(scope="module")
def cli_reports(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli")
    specs = [f"specs/{n}.yaml" for n in (*EXPLICIT, "quadruped-stand", "planar-four-cable")]
    import os

    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        for command in ("analyze", "optimize"):
            r = runner.invoke(app, [command, *specs, "-o", str(out / command), "-q"])
            assert r.exit_code == 0, r.output
    finally:
        os.chdir(cwd)
    return out


@pytest.mark.parametrize("name", [*EXPLICIT, "quadruped-stand", "planar-four-cable"])
@pytest.mark.parametrize("command", ["analyze", "optimize"])
def test_a_report_is_the_files_mapping(cli_reports, monkeypatch, name, command):
    monkeypatch.chdir(ROOT)
    report = getattr(graspcli, command)(f"specs/{name}.yaml")
    text = (cli_reports / command / f"{name}.report.json").read_text()
    assert report.to_json() == text  # byte for byte
    assert dict(report) == report.data == json.loads(text)
    assert report.name == name and report.status == "ok"


def test_typed_access(monkeypatch):
    monkeypatch.chdir(ROOT)
    r = graspcli.analyze("specs/cube-four-point.yaml")
    assert r.system == "grasp" and r.forces is None
    assert r.force_closure.dtype == bool and r.force_closure.tolist() == [g["force_closure"] for g in r.grasps]
    assert r.quality("epsilon_l1").tolist() == [g["quality"]["epsilon_l1"] for g in r.grasps]
    assert np.isnan(r.quality("no_such_metric")).all()
    cable = graspcli.optimize("specs/planar-four-cable.yaml")
    assert cable.forces["objective"] == "min_sum" and cable.grasps == []
    assert len(cable.tables["workspace"]) == cable["workspace"]["total"]


def test_load_spec_from_a_mapping(monkeypatch):
    doc = yaml.safe_load((SPECS / "cube-four-point.yaml").read_text())
    spec = graspcli.load_spec(doc, base=SPECS)
    assert spec.name == "cube-four-point" and graspcli.load_spec(spec) is spec
    from_file = graspcli.analyze(SPECS / "cube-four-point.yaml")
    from_map = graspcli.analyze(doc, base=SPECS)
    assert from_map["grasps"] == from_file["grasps"]
    assert from_map["spec"].endswith("<mapping>")
    anonymous = graspcli.load_spec({k: v for k, v in doc.items() if k != "name"})
    assert anonymous.name == "<mapping>"


def test_a_mapping_may_hold_numpy_arrays():
    doc = {"object": {"shape": {"sphere": np.float64(0.05)}}, "contacts": [
        {"position": np.array([0, 0, 0.05]), "normal": np.array([0, 0, -1.0]), "model": "soft", "mu_torsion": 0.01},
        {"position": [0, 0, -0.05], "normal": [0, 0, 1], "model": "soft", "mu_torsion": 0.01}]}
    assert graspcli.analyze(doc).force_closure.tolist() == [True]
    with pytest.raises(SpecError, match="object is not a spec value"):
        graspcli.load_spec({"name": object()})


def test_an_invalid_mapping_says_where():
    bad = {"object": {"shape": {"sphere": 0.05}}, "contacts": [{"position": [0, 0, 0.05], "normal": [0, 0, 0]}]}
    with pytest.raises(SpecError, match=r"contacts\[0\]\.normal: expected a non-zero 3-vector"):
        graspcli.load_spec(bad)
    with pytest.raises(SpecError, match="system: expected one of"):
        graspcli.load_spec({"system": "legs"})
    with pytest.raises(TypeError, match="a spec file's path or a mapping"):
        graspcli.load_spec(42)


def contacts_of(report: dict):
    g = report["grasps"][0]
    P = np.array([c["position"] for c in g["contacts"]])
    N = np.array([c["normal"] for c in g["contacts"]])
    mu = np.array([c["mu"] for c in g["contacts"]])
    mt = np.array([c["mu_torsion"] for c in g["contacts"]])
    return g, P, N, mu, mt, g["contacts"][0]["model"]


@pytest.mark.parametrize("name", EXPLICIT)
def test_array_functions_match_the_spec_path(cli_reports, name):
    report = json.loads((cli_reports / "analyze" / f"{name}.report.json").read_text())
    g, P, N, mu, mt, model = contacts_of(report)
    kw = dict(model=model, mu_torsion=mt, center=report["center_of_mass"], torque_length=report["torque_length"])
    fc = graspcli.force_closure(P, N, mu, **kw)
    assert fc.force_closure.tolist() == [g["force_closure"]] and fc.verified.all()
    np.testing.assert_allclose(fc.margin, [g["closure_margin"]], rtol=RTOL, atol=1e-12)
    if "epsilon_l1" in g["quality"]:
        eps = graspcli.epsilon(P, N, mu, cone_edges=report.get("cone_edges", 8), **kw)
        np.testing.assert_allclose(eps, [g["quality"]["epsilon_l1"]], rtol=RTOL, atol=1e-12)
    f = g["forces"]
    spec = graspcli.load_spec(SPECS / f"{name}.yaml")
    sol = graspcli.solve_forces(P, N, mu, report["external_wrench"], model=model, mu_torsion=mt,
                                center=report["center_of_mass"], objective=f["objective"],
                                max_normal_force=spec.forces.max_normal_force)
    assert sol.status.tolist() == [f["status"]]
    np.testing.assert_allclose(sol.value, [f["value"]], rtol=1e-8)
    np.testing.assert_allclose(sol.contact_forces[0], f["contact_forces"], rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(sol.normal_forces[0], f["normal_forces"], rtol=1e-7, atol=1e-9)
    assert sol.residual[0] < 1e-8 and sol.blocks[0]["method"] == f["method"]


def test_a_stack_is_its_grasps_one_by_one():
    rng = np.random.default_rng(7)
    base = np.array([[0.03, 0, 0.01], [-0.03, 0, 0.01], [0, 0.03, -0.01], [0, -0.03, -0.01]])
    normals = np.array([[-1.0, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0]])
    R = [random_rotation(rng) for _ in range(3)]
    P = np.stack([base @ r.T for r in R])
    N = np.stack([normals @ r.T for r in R])
    N[2, 2:] = N[2, 0]  # the third grasp: three contacts pushing one way, no closure
    P[2, 2:] = P[2, 0]
    w = np.array([0, 0, -2.943, 0, 0, 0])
    fc = graspcli.force_closure(P, N, 0.3, torque_length=0.05)
    eps = graspcli.epsilon(P, N, 0.3, torque_length=0.05)
    sol = graspcli.solve_forces(P, N, 0.3, w, objective="min_sum")
    assert fc.force_closure.shape == eps.shape == sol.value.shape == (3,)
    assert sol.contact_forces.shape == (3, 4, 3) and sol.normal_forces.shape == (3, 4)
    assert fc.force_closure.tolist() == [True, True, False] and eps[2] == 0
    for i in range(3):
        one = graspcli.force_closure(P[i], N[i], 0.3, torque_length=0.05)  # (k, 3): one grasp
        assert one.force_closure[0] == fc.force_closure[i] and one.margin[0] == fc.margin[i]
        assert graspcli.epsilon(P[i], N[i], 0.3, torque_length=0.05)[0] == eps[i]
    # a rotated grasp under the rotated load: the same optimal cost (the exact cones turn with the grasp)
    turned = np.stack([np.r_[r @ w[:3], r @ w[3:]] for r in R[:2]])
    upright = graspcli.solve_forces(base, normals, 0.3, w, objective="min_sum")
    np.testing.assert_allclose(graspcli.solve_forces(P[:2], N[:2], 0.3, turned, objective="min_sum").value,
                               upright.value.repeat(2), rtol=1e-7)


def test_per_grasp_and_per_contact_friction_broadcast():
    P = np.array([[[0.05, 0, 0], [-0.05, 0, 0]]] * 2)
    N = -P / np.linalg.norm(P, axis=2, keepdims=True)
    fc = graspcli.force_closure(P, N, [0.5, 0.5], model="soft finger", mu_torsion=0.01)
    assert fc.force_closure.tolist() == [True, True]
    fc = graspcli.force_closure(P, N, [[0.5, 0.5], [0.5, 0.5]], model="point")
    assert fc.force_closure.tolist() == [False, False]  # two point contacts never resist a torque about their axis


@pytest.mark.parametrize("args, match", [
    (dict(positions=np.zeros((2, 3, 4)), normals=np.zeros((2, 3, 4))), r"positions: expected shape \(n, k, 3\)"),
    (dict(positions=np.ones((1, 2, 3)), normals=np.ones((1, 3, 3))), "normals: expected the shape of positions"),
    (dict(positions=np.ones((1, 2, 3)), normals=np.array([[[1.0, 0, 0], [0, 0, 0]]])), r"normals\[0, 1\]: expected a non-zero"),
    (dict(positions=np.ones((1, 2, 3)), normals=np.ones((1, 2, 3)), mu=[0.5, 0.5, 0.5]), "mu: expected a number"),
    (dict(positions=np.ones((1, 2, 3)), normals=np.ones((1, 2, 3)), model="pointy"), "model: .*did you mean 'point'"),
])
def test_bad_arrays_are_named(args, match):
    with pytest.raises(ValueError, match=match):
        graspcli.force_closure(**args)


_BOX = np.array([[[0.03, 0, 0], [-0.03, 0, 0], [0, 0.03, 0], [0, -0.03, 0]]])
_INWARD = -_BOX / np.linalg.norm(_BOX, axis=2, keepdims=True)


def _as_spec(P, N, mu=0.5, model="point", mu_torsion=0.0):
    return {"object": {"shape": {"box": [0.06, 0.06, 0.06]}}, "defaults": {"model": model, "mu": mu,
            "mu_torsion": mu_torsion}, "contacts": [{"position": p.tolist(), "normal": n.tolist()}
                                                   for p, n in zip(P[0], N[0])]}


@pytest.mark.parametrize("kwargs, spec_key, match", [
    # the values the spec path refuses (graspcli.tol's bounds): with μ = 1e300 the closure verdict said True, ε 0
    # and the force solve failed; positions of 1e200 m were refused only as an infinite torque_length nobody gave
    (dict(mu=1e300), "defaults.mu", r"mu\[0, 0\]: expected a friction coefficient in \[1e-06, 100\].*got 1e\+300"),
    (dict(mu=1e-9), "defaults.mu", r"mu\[0, 0\]: expected a friction coefficient .*got 1e-09"),
    (dict(mu=[[0.5, 0.5, np.nan, 0.5]]), None, r"mu\[0, 2\]: expected a friction coefficient .*got nan"),
    (dict(positions=_BOX * 1e9), "contacts[0].position", r"positions\[0, 0, 0\]: expected coordinates within ±1e\+06 m"),
    (dict(model="soft", mu_torsion=1e-12), "defaults.mu_torsion", r"mu_torsion\[0, 0\]: expected a torsional friction"),
    (dict(center=[0, 0, 1e7]), None, r"center\[0, 2\]: expected coordinates within"),
    (dict(torque_length=0.0), None, r"torque_length\[0\]: expected a positive length"),
    (dict(torque_length=np.inf), None, r"torque_length\[0\]: expected a positive length of at most 1e\+06 m, got inf"),
    (dict(positions=np.tile(_BOX, (1, 257, 1)), normals=np.tile(_INWARD, (1, 257, 1))), "contacts",
     "positions: expected at most 1024 contacts a grasp, got 1028"),
])
def test_the_arrays_refuse_what_the_spec_refuses(kwargs, spec_key, match):
    args = {"positions": _BOX, "normals": _INWARD, **kwargs}
    for call in (graspcli.force_closure, graspcli.epsilon):
        with pytest.raises(ValueError, match=match):
            call(**args)
    if spec_key is not None:  # the same value in a spec
        with pytest.raises(SpecError, match=re.escape(spec_key)):
            graspcli.load_spec(_as_spec(args["positions"], args["normals"],
                                        **{k: v for k, v in kwargs.items() if k not in ("positions", "normals")}))


def test_solve_forces_refuses_unbounded_loads_and_force_limits():
    with pytest.raises(ValueError, match=r"wrench\[0, 2\]: expected finite components within ±1e\+12"):
        graspcli.solve_forces(_BOX, _INWARD, 0.5, [0, 0, -1e300, 0, 0, 0])
    for fmax in (0.0, -1.0, np.inf, 1e300):
        with pytest.raises(ValueError, match=r"max_normal_force\[0, 0\]: expected a positive force"):
            graspcli.solve_forces(_BOX, _INWARD, 0.5, [0, 0, -1, 0, 0, 0], max_normal_force=fmax)
    ok = graspcli.solve_forces(_BOX, _INWARD, 0.5, [0, 0, -1, 0, 0, 0], max_normal_force=100.0)
    assert ok.status.tolist() == ["optimal"]


def test_an_empty_stack_gives_empty_results():
    none, normals = np.empty((0, 4, 3)), np.empty((0, 4, 3))
    forces = graspcli.solve_forces(none, normals, 0.5, np.zeros(6))  # raised IndexError
    assert forces.status.shape == forces.value.shape == forces.residual.shape == (0,) and forces.blocks == ()
    assert forces.contact_forces.shape == (0, 4, 3) and forces.normal_forces.shape == (0, 4)
    assert graspcli.force_closure(none, normals).force_closure.shape == (0,)
    assert graspcli.epsilon(none, normals).shape == (0,)


def test_a_method_that_does_not_solve_the_objective_names_those_that_do():
    P = np.array([[[0.05, 0, 0], [-0.05, 0, 0]]])
    with pytest.raises(SolverError, match="available for objective 'min_normal_sum': clarabel, batched"):
        graspcli.solve_forces(P, -P, 0.5, np.zeros(6), objective="min_sum", method="newton")
    with pytest.raises(ValueError, match="norm: expected 'l1' or 'linf'"):
        graspcli.epsilon(P, -P, 0.5, norm="l2")
