"""The array functions' inputs: per-grasp and per-contact values, types, normals of any length, read-only results."""
from __future__ import annotations

import copy
import json
import pickle
import warnings

import numpy as np
import pytest

import graspcli
from graspcli.contact.models import Contact
from graspcli.errors import SolverError

from conftest import SPECS

#: two grasps (n = 2) of two soft antipodal contacts (k = 2): where "one per grasp" and "one per contact" meet
P2 = np.array([[[0.05, 0, 0], [-0.05, 0, 0]]] * 2)
N2 = -P2 / 0.05
SOFT = dict(model="soft", mu_torsion=0.01)
LOAD = [0, 0, -9.81, 0, 0, 0]
ONE_P, ONE_N = P2[:1], N2[:1]


def _calls(**kw):
    """The three array functions, each called on the n = k = 2 stack with ``kw``."""
    return [lambda: graspcli.force_closure(P2, N2, **{"mu": 0.5, **SOFT, **kw}),
            lambda: graspcli.epsilon(P2, N2, **{"mu": 0.5, **SOFT, **kw}),
            lambda: graspcli.solve_forces(P2, N2, wrench=LOAD, **{"mu": 0.5, **SOFT, **kw})]


# -- 1. one per grasp or one per contact -----------------------------------------

@pytest.mark.parametrize("name, values", [("mu", [0.05, 1.0]), ("mu_torsion", [0.01, 0.02])])
def test_n_values_for_n_grasps_of_n_contacts_are_ambiguous(name, values):
    # mu=[0.05, 1.0] was read per contact for two grasps, per grasp for three
    for call in _calls(**{name: np.array(values)}):
        with pytest.raises(ValueError, match=rf"{name}: a 1-D array of 2 values is ambiguous for n=2 grasps of "
                                             rf"k=2 contacts.*\(2, 1\) array.*\(1, 2\)"):
            call()


def test_max_normal_force_of_n_values_is_ambiguous_too():
    with pytest.raises(ValueError, match=r"max_normal_force: a 1-D array of 2 values is ambiguous"):
        graspcli.solve_forces(P2, N2, 0.5, LOAD, max_normal_force=np.array([4.0, 100.0]), **SOFT)


def test_a_column_is_one_per_grasp_and_a_row_one_per_contact():
    mu = [0.05, 1.0]
    one_by_one = [graspcli.epsilon(ONE_P, ONE_N, m, **SOFT)[0] for m in mu]
    assert one_by_one[0] != one_by_one[1]
    np.testing.assert_array_equal(graspcli.epsilon(P2, N2, [[0.05], [1.0]], **SOFT), one_by_one)  # (n, 1)
    per_contact = graspcli.epsilon(P2, N2, [[0.05, 1.0]] * 2, **SOFT)  # (n, k)
    np.testing.assert_array_equal(graspcli.epsilon(P2, N2, [[0.05, 1.0]], **SOFT), per_contact)  # (1, k)
    assert per_contact[0] == per_contact[1] != one_by_one[0]
    fc = graspcli.force_closure(P2, N2, 0.5, model="soft", mu_torsion=[[0.01], [0.02]])
    for g, mt in enumerate((0.01, 0.02)):
        assert fc.margin[g] == graspcli.force_closure(ONE_P, ONE_N, 0.5, model="soft", mu_torsion=mt).margin[0]
    sol = graspcli.solve_forces(P2, N2, 0.5, LOAD, max_normal_force=[[4.0], [100.0]], **SOFT)
    assert sol.status.tolist() == ["infeasible", "optimal"]  # 9.81 N a contact is needed
    sol = graspcli.solve_forces(P2, N2, 0.5, LOAD, max_normal_force=[[100.0, 4.0]], **SOFT)
    assert sol.status.tolist() == ["infeasible", "infeasible"]


def test_the_unambiguous_forms_are_read_as_before():
    P3, N3 = np.concatenate([P2, ONE_P]), np.concatenate([N2, ONE_N])
    mu = [0.05, 1.0, 1.0]
    one_by_one = [graspcli.epsilon(ONE_P, ONE_N, m, **SOFT)[0] for m in mu]
    np.testing.assert_array_equal(graspcli.epsilon(P3, N3, mu, **SOFT), one_by_one)  # (n,), n != k: per grasp
    np.testing.assert_array_equal(graspcli.epsilon(P3, N3, [0.05, 1.0], **SOFT),  # (k,), n != k: per contact
                                  graspcli.epsilon(P3, N3, [[0.05, 1.0]] * 3, **SOFT))
    # n equal values are the same either way: still accepted
    np.testing.assert_array_equal(graspcli.epsilon(P2, N2, [0.5, 0.5], **SOFT), graspcli.epsilon(P2, N2, 0.5, **SOFT))
    one = graspcli.epsilon(ONE_P, ONE_N, [0.5], **SOFT)  # n = k = 1 is not ambiguous
    np.testing.assert_array_equal(one, graspcli.epsilon(ONE_P, ONE_N, 0.5, **SOFT))


def test_a_torque_length_per_grasp():
    # documented "float or (n,)", refused as "expected (1,) or (n, 1)"
    lengths = [0.05, 0.1]
    eps = graspcli.epsilon(P2, N2, 0.5, torque_length=lengths, **SOFT)
    np.testing.assert_array_equal(eps, [graspcli.epsilon(ONE_P, ONE_N, 0.5, torque_length=t, **SOFT)[0]
                                        for t in lengths])
    with pytest.raises(ValueError, match=r"torque_length: expected a number or \(n,\) values for n=2 grasps"):
        graspcli.epsilon(P2, N2, 0.5, torque_length=[0.05, 0.1, 0.2], **SOFT)


def test_a_shape_that_fits_neither_names_the_forms():
    with pytest.raises(ValueError, match=r"mu: expected a number, \(n,\), \(k,\), \(n, 1\), \(1, k\) or \(n, k\) "
                                         r"values for n=2 grasps of k=2 contacts, got shape \(3,\)"):
        graspcli.epsilon(P2, N2, [0.5, 0.5, 0.5], **SOFT)


# -- 2. types ----------------------------------------------------------------------

@pytest.mark.parametrize("edges", [3.9, 8.5, float("inf"), float("nan")])
def test_cone_edges_that_are_not_whole_are_refused(edges):
    # 3.9 ran as 3
    with pytest.raises(ValueError, match=r"cone_edges: expected a whole number"):
        graspcli.epsilon(ONE_P, ONE_N, 0.5, cone_edges=edges, **SOFT)


@pytest.mark.parametrize("edges", ["8", None, True, np.bool_(True), [8], 8 + 0j, b"8"])
def test_cone_edges_that_are_not_numbers_are_type_errors(edges):
    # "8" ran as 8; None raised int()'s own message
    with pytest.raises(TypeError, match=r"cone_edges: expected a whole number \(an int\)"):
        graspcli.epsilon(ONE_P, ONE_N, 0.5, cone_edges=edges, **SOFT)


def test_cone_edges_take_what_analysis_cone_edges_takes():
    four = graspcli.epsilon(ONE_P, ONE_N, 0.5, cone_edges=4, **SOFT)
    for same in (4.0, np.int64(4), np.uint8(4), np.float64(4.0), np.float32(4.0)):  # a whole float, as in a spec
        assert graspcli.epsilon(ONE_P, ONE_N, 0.5, cone_edges=same, **SOFT) == four
    with pytest.raises(ValueError, match=r"cone_edges: expected at least 3, got 2"):
        graspcli.epsilon(ONE_P, ONE_N, 0.5, cone_edges=2)
    with pytest.raises(ValueError, match=r"cone_edges: expected at most 256 edges per cone.*got 257"):
        graspcli.epsilon(ONE_P, ONE_N, 0.5, cone_edges=257)
    spec = {"object": {"shape": {"sphere": 0.05}}, "analysis": {"cone_edges": 4.0},
            "contacts": [{"position": [0.05, 0, 0], "normal": [-1, 0, 0]}]}
    assert graspcli.load_spec(spec).cone_edges == 4


@pytest.mark.parametrize("kwargs, match", [
    (dict(mu="0.5"), r"mu: expected real numbers, got a string '0\.5'"),
    (dict(mu=["0.5", "0.5"]), r"mu: expected real numbers, got strings"),
    (dict(mu=True), r"mu: expected real numbers, got booleans"),
    (dict(mu=None), r"mu: expected real numbers, got None"),
    (dict(mu=[0.5, None]), r"mu\[1\]: expected a real number, got None"),
    (dict(mu=0.5 + 0j), r"mu: expected real numbers, got complex numbers"),
    (dict(mu_torsion="0.01"), r"mu_torsion: expected real numbers, got a string"),
    (dict(positions=ONE_P + 1j), r"positions: expected real numbers, got complex numbers"),
    (dict(normals=ONE_N.astype(str)), r"normals: expected real numbers, got strings"),
    (dict(center=["0", "0", "0"]), r"center: expected real numbers, got strings"),
    (dict(torque_length="0.05"), r"torque_length: expected real numbers, got a string"),
])
def test_numbers_must_be_real_numbers(kwargs, match):
    # strings were parsed and complex numbers lost their imaginary part (with only a ComplexWarning)
    args = {"positions": ONE_P, "normals": ONE_N, **SOFT, **kwargs}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for call in (graspcli.force_closure, graspcli.epsilon):
            with pytest.raises(TypeError, match=match):
                call(**args)


def test_solve_forces_numbers_must_be_real_numbers_even_for_no_grasps():
    none = np.zeros((0, 2, 3))
    for args in (dict(wrench="1"), dict(max_normal_force="4"), dict(max_normal_force=[1j, 1j])):
        for P in (ONE_P, none):
            with pytest.raises(TypeError, match=r"(wrench|max_normal_force): expected real numbers"):
                graspcli.solve_forces(P, -P / 0.05 if len(P) else none, 0.5, **{"wrench": LOAD, **args})


def test_nested_lists_of_unequal_lengths_are_named():
    with pytest.raises(ValueError, match=r"positions: expected a regular array of numbers"):
        graspcli.force_closure([[[0.05, 0, 0], [-0.05, 0]]], ONE_N, 0.5)


def test_numbers_of_every_numeric_type_are_accepted():
    base = graspcli.force_closure(ONE_P, ONE_N, 0.5, **SOFT).margin
    for mu in (np.float32(0.5), np.array([0.5, 0.5], dtype=np.float16), [[0.5, 0.5]]):
        assert graspcli.force_closure(ONE_P, ONE_N, mu, **SOFT).margin == base
    ints = graspcli.force_closure(np.array([[[1, 0, 0], [-1, 0, 0]]]), np.array([[[-1, 0, 0], [1, 0, 0]]]), 1,
                                  model="soft", mu_torsion=1).force_closure
    assert ints.tolist() == [True]
    from fractions import Fraction

    assert graspcli.force_closure(ONE_P, ONE_N, Fraction(1, 2), **SOFT).margin == base  # a numbers.Real


@pytest.mark.parametrize("norm", [["l1"], None, 3, "L2", b"l1"])
def test_an_unknown_norm_names_the_choices(norm):
    # ["l1"] raised "unhashable type: 'list'"
    with pytest.raises(ValueError, match=r"norm: expected 'l1' or 'linf', got "):
        graspcli.epsilon(ONE_P, ONE_N, 0.5, norm=norm)


@pytest.mark.parametrize("objective", [["min_norm"], "zz", None, 3])
@pytest.mark.parametrize("P", [ONE_P, np.zeros((0, 2, 3))], ids=["one grasp", "no grasps"])
def test_an_unknown_objective_names_the_choices(objective, P):
    # ["min_norm"] raised "unhashable type: 'list'", and an empty stack took any objective
    with pytest.raises(ValueError, match=r"objective: expected one of 'min_normal_sum', 'min_max_normal', 'min_norm'"
                                         r".* \(or an alias: 'min_sum', 'min_max'\), got "):
        graspcli.solve_forces(P, -P / 0.05, 0.5, LOAD, objective=objective)


def test_an_objective_suggests_the_nearest_name():
    with pytest.raises(ValueError, match=r"got 'min_nrom' \(did you mean 'min_norm'\?\)"):
        graspcli.solve_forces(ONE_P, ONE_N, 0.5, LOAD, objective="min_nrom")


@pytest.mark.parametrize("model", [["point"], None, 3, "pointy"])
@pytest.mark.parametrize("P", [ONE_P, np.zeros((0, 2, 3))], ids=["one grasp", "no grasps"])
def test_an_unknown_model_names_the_choices(model, P):
    with pytest.raises(ValueError, match=r"^model: expected one of 'frictionless', 'point', 'soft'"):
        graspcli.force_closure(P, -P / 0.05, 0.5, model=model)


@pytest.mark.parametrize("method", [["clarabel"], 3, "zz"])
def test_an_unknown_method_names_the_methods(method):
    with pytest.raises(SolverError, match=r"unknown force method .*; methods available for objective "
                                          r"'min_normal_sum': clarabel, batched"):
        graspcli.solve_forces(ONE_P, ONE_N, 0.5, LOAD, method=method)


# -- 3. normals of any length --------------------------------------------------------

@pytest.mark.parametrize("scale", [1e300, 1e-200, 1e-13, 1.7e308])
def test_a_normal_of_any_finite_length_is_a_direction(scale):
    # 1e300 overflowed ("expected a non-zero vector, got [-1e+300, ...]" and RuntimeWarnings); 1e-200 counted as zero
    rng = np.random.default_rng(3)
    D = rng.normal(size=(4, 3, 3))
    D /= np.max(np.abs(D), axis=2, keepdims=True)  # largest component ±1: scale * D stays finite
    P = -0.05 * D / np.linalg.norm(D, axis=2, keepdims=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        systems = graspcli.wrench_systems(P, D * scale, 0.5)
        unit = graspcli.wrench_systems(P, D, 0.5)
        for s, u in zip(systems, unit):
            for c, cu in zip(s.contacts, u.contacts):
                np.testing.assert_allclose(c.normal, cu.normal, rtol=0, atol=4e-16)
                np.testing.assert_allclose(c.frame, cu.frame, rtol=0, atol=4e-15)
        fc = graspcli.force_closure(ONE_P, ONE_N * scale, 0.5, **SOFT)
    assert fc.force_closure.tolist() == [True] and fc.margin == graspcli.force_closure(ONE_P, ONE_N, 0.5, **SOFT).margin


def test_a_subnormal_normal_is_a_direction():
    N = np.array([[[-5e-324, 0, 0], [5e-324, 5e-324, 0]]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = graspcli.wrench_systems(ONE_P, N, 0.5)[0]
    assert s.contacts[0].normal.tolist() == [-1.0, 0.0, 0.0]
    np.testing.assert_allclose(s.contacts[1].normal, [0.5**0.5, 0.5**0.5, 0], rtol=0, atol=2e-16)


def test_ordinary_normals_are_normalised_as_before():
    # bit for bit what a Contact does with the normal as given (the code before rescaling)
    rng = np.random.default_rng(11)
    D = rng.normal(size=(50, 4, 3)) * 10.0 ** rng.uniform(-11, 11, size=(50, 4, 1))
    P = rng.uniform(-0.1, 0.1, size=D.shape)
    D[0, 0] = [1e-12, 1e-12, 0]  # just longer than ZERO_NORMAL: the plain path
    for s, g in zip(graspcli.wrench_systems(P, D, 0.5), range(len(D))):
        for j, c in enumerate(s.contacts):
            direct = Contact(P[g, j], D[g, j], "point", 0.5)
            assert c.normal.tobytes() == direct.normal.tobytes() and c.frame.tobytes() == direct.frame.tobytes()
    planar = rng.normal(size=(20, 3, 2))
    for s, g in zip(graspcli.wrench_systems(planar * 0.05, planar, 0.5), range(len(planar))):
        for j, c in enumerate(s.contacts):
            assert c.normal.tobytes() == Contact(planar[g, j] * 0.05, planar[g, j], "point", 0.5).normal.tobytes()


def test_bad_normals_name_their_index():
    N = np.array([[[-1.0, 0, 0], [1, 0, 0]], [[-1.0, 0, 0], [0, 0, 0]]])
    with pytest.raises(ValueError, match=r"normals\[1, 1\]: expected a non-zero 3-vector"):
        graspcli.force_closure(P2, N, 0.5)
    N[1, 1] = [1, np.inf, 0]
    with pytest.raises(ValueError, match=r"normals\[1, 1, 1\]: expected finite numbers, got inf"):
        graspcli.force_closure(P2, N, 0.5)


# -- 4. read-only results ------------------------------------------------------------

@pytest.fixture(scope="module")
def report():
    return graspcli.analyze(SPECS / "mls-soft-box.yaml")


def test_a_report_cannot_be_changed(report):
    text = report.to_json()
    grasp = report["grasps"][0]
    with pytest.raises(TypeError, match="read-only"):
        grasp["force_closure"] = False  # changed to_json(), "the report file's text, byte for byte"
    for change in (lambda: report.data.update(x=1), lambda: report["grasps"].append({}),
                   lambda: grasp["contacts"][0]["position"].__setitem__(0, 1.0), lambda: grasp.pop("quality"),
                   lambda: report["grasps"].sort(), lambda: grasp.setdefault("x", 1), lambda: grasp.clear()):
        with pytest.raises(TypeError, match="read-only"):
            change()
    dict.__setitem__(grasp, "force_closure", False)  # around the guard on purpose: the text stays the file's
    assert report.to_json() == text
    dict.__setitem__(grasp, "force_closure", True)


def test_a_report_reads_as_plain_json(report):
    text = report.to_json()
    assert report.data == json.loads(text) and json.dumps(report.data, sort_keys=True) == json.dumps(
        json.loads(text), sort_keys=True)
    mine = copy.deepcopy(report.data)  # a plain, changeable copy
    assert type(mine) is dict and type(mine["grasps"]) is list and mine == report.data
    mine["grasps"][0]["force_closure"] = False
    assert type(report["grasps"][0].copy()) is dict and type(copy.copy(report["grasps"])) is list
    again = pickle.loads(pickle.dumps(report))
    assert again.data == report.data and again.to_json() == text
    with pytest.raises(TypeError, match="read-only"):
        again["grasps"][0]["force_closure"] = False


def test_tables_and_profile_are_read_only():
    r = graspcli.optimize(SPECS / "planar-four-cable.yaml")
    with pytest.raises(TypeError, match="read-only"):
        r.tables["workspace"][0]["x"] = 1
    hand = graspcli.analyze(SPECS / "parallel-jaw-box.yaml")
    assert hand.profile
    with pytest.raises(TypeError, match="read-only"):
        hand.profile["x"] = 1


def test_a_report_built_from_a_mapping_writes_it():
    r = graspcli.api.Report({"name": "x", "grasps": [{"force_closure": True}]})
    assert json.loads(r.to_json()) == {"name": "x", "grasps": [{"force_closure": True}]}


def test_the_arrays_of_results_are_read_only():
    fc = graspcli.force_closure(ONE_P, ONE_N, 0.5, **SOFT)
    res = fc.results[0]
    for arr in (fc.force_closure, fc.margin, fc.verified, res.internal_force, res.singular_values):
        with pytest.raises(ValueError, match="read-only"):
            arr[...] = 0  # flipped the verdict and zeroed the certificate of a "verified" grasp
    no = graspcli.force_closure(ONE_P, ONE_N, 0.5)  # two point contacts: a separating wrench
    with pytest.raises(ValueError, match="read-only"):
        no.results[0].separating_wrench[0] = 0
    sol = graspcli.solve_forces(ONE_P, ONE_N, 0.5, LOAD, **SOFT)
    for arr in (sol.status, sol.value, sol.contact_forces, sol.normal_forces, sol.residual):
        with pytest.raises(ValueError, match="read-only"):
            arr[...] = 0
    with pytest.raises(TypeError, match="read-only"):
        sol.blocks[0]["status"] = "optimal"
    with pytest.raises(TypeError, match="read-only"):
        sol.blocks[0]["normal_forces"][0] = 0.0
    for arr in (graspcli.solve_forces(np.zeros((0, 2, 3)), np.zeros((0, 2, 3)), 0.5).contact_forces,):
        assert not arr.flags.writeable
