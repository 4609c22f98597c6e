"""Numbers at the seams: tolerances scaled to the problem, size guards, certified optima."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from graspcli.contact import Contact
from graspcli.forces import build_force_program, forces_block, solve
from graspcli.forces.certificates import admissible as _admissible
from graspcli.tol import CONE_FEAS_TOL, FORCE_ABS_FLOOR
from graspcli.wrench import WrenchSystem

from conftest import ROOT, box_contacts


def _box(load) -> WrenchSystem:
    return WrenchSystem(box_contacts(), np.asarray(load, dtype=float), np.zeros(3), 0.05)


# -- zero load (issue item 14) ------------------------------------------------

@pytest.mark.parametrize("objective", ["min_normal_sum", "min_max_normal", "min_norm"])
@pytest.mark.parametrize("closed", [True, False])
def test_zero_load_is_optimal_with_zero_forces(objective, closed):
    contacts = box_contacts() if closed else box_contacts()[:2]  # two opposed point contacts: not force closure
    sysm = WrenchSystem(contacts, np.zeros(6), np.zeros(3), 0.05)
    sol = solve(build_force_program(sysm, objective))
    assert sol.status == "optimal", sol.message
    assert sol.value == 0.0 and sol.residual == 0.0
    block = forces_block(sysm, sol)
    assert block["normal_forces"] == [0.0] * len(contacts)
    assert block["friction_use"] == [0.0] * len(contacts)


def test_zero_load_with_a_lower_bound_is_solved_not_shortcut():
    sysm = _box(np.zeros(6))
    sol = solve(build_force_program(sysm, "min_normal_sum", fn_min=1.0))
    assert sol.status == "optimal" and sol.iterations > 0
    assert np.all(sol.x[sysm.normal_indices] >= 1.0 - 1e-7)


def test_cone_tolerance_has_an_absolute_floor_and_scales_with_the_problem():
    unloaded = build_force_program(_box(np.zeros(6)), "min_normal_sum")
    assert unloaded.feasibility_tolerance(np.zeros(12)) == FORCE_ABS_FLOOR
    heavy = build_force_program(_box([0, 0, -1e4, 0, 0, 0]), "min_normal_sum")
    assert heavy.feasibility_tolerance() == pytest.approx(CONE_FEAS_TOL * 1e4)
    bounded = build_force_program(_box(np.zeros(6)), "min_normal_sum", fn_max=200.0)
    assert bounded.feasibility_tolerance() == pytest.approx(CONE_FEAS_TOL * 200.0)
    # rounding-level excursion at zero load (the depth clarabel returned: -1.54e-24 N) is on the cone
    x = np.zeros(12)
    x[0] = 1.54e-24  # tangential force with fn = 0 on contact 0
    assert _admissible(unloaded, x)
    # a real excursion is not, at any scale
    x[0] = 1e-3
    assert not _admissible(unloaded, x)
    y = np.zeros(12)
    y[0], y[2] = 1.0, 1.0  # |ft| = 1 > mu fn = 0.3: depth -0.7 N
    assert not _admissible(heavy, y * 1e4) and not _admissible(heavy, y)


def test_tiny_load_is_solved_to_a_tolerance_above_zero():
    """A load of 1e-14 N: clarabel's absolute accuracy (1e-11 N) is above the load itself."""
    sysm = _box([0, 0, -1e-14, 0, 0, 0])
    sol = solve(build_force_program(sysm, "min_normal_sum"))
    assert sol.status == "optimal", sol.message
    assert abs(sol.value) < 1e-9


@pytest.fixture(scope="module")
def synthesis_out(tmp_path_factory):
    """specs/sampling/ellipsoid-synthesis.yaml analysed (no mass: zero load) and rendered."""
    out = tmp_path_factory.mktemp("synthesis")
    run = subprocess.run([sys.executable, "-m", "graspcli", "analyze", str(ROOT / "specs/sampling/ellipsoid-synthesis.yaml"),
                          "-o", str(out), "-q"], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    return out


def test_ellipsoid_synthesis_spec_reports_optimal_zero_forces(synthesis_out):
    report = json.loads((synthesis_out / "ellipsoid-synthesis.report.json").read_text())
    for g in report["grasps"]:
        assert g["forces"]["status"] == "optimal"
        assert g["forces"]["value"] == 0.0
        assert g["forces"]["normal_forces"] == [0.0, 0.0, 0.0]


def test_synthesis_pictures_and_page_show_the_synthesized_grasp_as_the_result(synthesis_out):
    pytest.importorskip("matplotlib")
    import re

    from graspcli.render import RenderOptions, render_paths
    from graspcli.render.sampled import grasp_title
    from graspcli.render.grasp import grasp_caption, grasp_geometry
    from graspcli.render.html import index_html
    from graspcli.render.scene import open_context, object_geometry, result_index

    path = synthesis_out / "ellipsoid-synthesis.report.json"
    report = json.loads(path.read_text())
    assert [g["role"] for g in report["grasps"]] == ["start", "synthesized"]
    assert result_index(report) == 1
    ctx = open_context(path)
    g1 = report["grasps"][1]
    lines = grasp_caption(report, g1, grasp_geometry(report, g1, object_geometry(ctx), [None] * 3), 2)
    assert "grasp 1 (synthesized, from the start grasp 0)" in lines[0] and "best" not in lines[0]
    assert lines[1].startswith("force closure")
    assert grasp_title(report, report["grasps"][0], 0).startswith("start id 0")
    assert grasp_title(report, g1, 1).startswith("synthesized id 1")
    render_paths([synthesis_out], RenderOptions())
    page = re.sub(r"<[^>]+>", " ", index_html(synthesis_out))
    assert "best of" not in page
    row = page[page.index("ellipsoid-synthesis"):]
    # the result's verdict (force closure, margin ≈ 1) leads the row; the start is named as the start
    assert re.search(r"force closure\s+\(margin 1\)\s+synthesized from a start grasp that is not force closure", row)


def test_batched_zero_load_is_exactly_zero():
    from graspcli.forces.stacked import solve_batch

    sysm = _box(np.zeros(6))
    loaded = _box([0, 0, -2.943, 0, 0, 0])
    sols = solve_batch([build_force_program(sysm, "min_norm"), build_force_program(loaded, "min_norm")])
    assert sols[0].status == "optimal" and sols[0].value == 0.0 and not sols[0].extra
    assert sols[1].status == "optimal" and sols[1].value > 0.0


# -- size guards in Python integers (issue item 10) -----------------------------

def _many_contacts(k: int, model: str = "point", seed: int = 1) -> WrenchSystem:
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(k, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    cs = tuple(Contact(0.05 * x, -x, model, 0.5, 0.01) for x in d)
    return WrenchSystem(cs, np.zeros(6), np.zeros(3), 0.05)


def test_tile_count_is_exact_beyond_int64():
    from graspcli.quality.minkowski import face_counts, tile_count
    from graspcli.quality.wrench_space import linf_polytopes

    sysm = _many_contacts(30)
    polys = linf_polytopes(sysm, 8)
    counts = face_counts(polys[0])
    assert counts == [9, 16, 9, 1]  # a pyramid over an octagon: vertices, edges, facets, itself
    # every contact is the same pyramid: coefficient of z^6 in (9 + 16 z + 9 z² + z³)^30, by brute force
    coeffs = [1]
    for _ in range(30):
        coeffs = [sum(coeffs[i] * [9, 16, 9, 1][j - i] for i in range(len(coeffs)) if 0 <= j - i <= 3) for j in range(len(coeffs) + 3)]
    expected = coeffs[6]
    assert expected > 2**63 and tile_count(polys, 6) == expected


@pytest.mark.parametrize("k, model", [(30, "point"), (200, "point"), (30, "soft")])
def test_volume_linf_declines_quickly_on_many_contacts(k, model):
    import time

    from graspcli.quality import evaluate
    from graspcli.quality.context import QualityContext

    sysm = _many_contacts(k, model)
    t0 = time.perf_counter()
    ctx = QualityContext(sysm, cone_edges=8)
    values = evaluate(["volume_linf"], ctx)
    assert values["volume_linf"] is None
    assert time.perf_counter() - t0 < 60.0  # a guard, not a timing: the old code hung
    ev = ctx.evidence()["volume_linf"]
    assert ev["status"] == "declined" and ev["face_tuples"] > ev["limit"]
    json.dumps(ev, allow_nan=False)  # a JSON number, however large the count


def test_workspace_grid_guard_counts_the_product(tmp_path):
    spec = (ROOT / "specs/planar-four-cable.yaml").read_text()
    import yaml

    raw = yaml.safe_load(spec)
    # each axis within its own limit, the product (10^12 positions) far beyond the grid's; counted in
    # Python integers, so no product can wrap (2^31 x 2^33 was 0 in int64)
    raw["workspace"] = {"grid": {"x": [-0.1, 0.1, 10**6], "y": [-0.1, 0.1, 10**6]}}
    p = tmp_path / "huge-grid.yaml"
    p.write_text(yaml.safe_dump(raw))
    run = subprocess.run([sys.executable, "-m", "graspcli", "validate", str(p)], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 2, run.stderr
    assert "workspace.grid" in run.stderr and "exceed the limit" in run.stderr


# -- batched SOCP optima are certified, else clarabel's (issue item 15) ---------------------------

def _random_soft_programs(seed: int, count: int, objective: str):
    """Four soft contacts on a 5 cm sphere with a random load (no closure filter: some are infeasible)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        d = rng.normal(size=(4, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        cs = tuple(Contact(0.05 * x, -x, "soft", float(rng.uniform(0.4, 0.9)), float(rng.uniform(0.002, 0.01))) for x in d)
        w = np.concatenate((rng.normal(size=3), 0.02 * rng.normal(size=3)))
        out.append(build_force_program(WrenchSystem(cs, w, np.zeros(3), 0.05), objective))
    return out


@pytest.mark.parametrize("objective", ["min_normal_sum", "min_norm"])
def test_batched_optima_agree_with_clarabel_to_1e7(objective):
    from graspcli.forces.stacked import solve_batch
    from graspcli.forces.solvers.exact_cone import solve as clarabel

    programs = _random_soft_programs(7, 1000, objective)
    sols = solve_batch(programs)
    fallbacks = 0
    for p, s in zip(programs, sols):
        ref = clarabel(p)
        assert s.status == ref.status, (s.status, ref.status, s.message)
        if s.ok:
            assert abs(s.value - ref.value) <= 1e-7 * max(1e-300, abs(ref.value)), (s.value, ref.value, s.extra)
            if "fallback" in s.extra:
                fallbacks += 1
                assert s.extra["fallback"].endswith("solved by clarabel") or s.extra["fallback"].startswith("clarabel")
    assert fallbacks < 0.5 * len(programs)  # the kernel certifies most of them itself


def _pinned_min_norm():
    """A min_norm problem on which clarabel at 1e-11 stopped 'AlmostSolved' 3.7e-7 above the optimum."""
    pos = [[0.03804900305692765, -0.03057766456993194, 0.010829579669712004],
           [-0.047860237382949464, -0.010677976160714022, 0.009766191824808158],
           [-0.047936741475870986, -0.01417419580870604, -0.0010774923906789447],
           [0.02096639938922731, -0.019265378634568578, 0.04110055088095678]]
    nrm = [[-0.760980061138553, 0.6115532913986389, -0.21659159339424008],
           [0.9572047476589893, 0.21355952321428046, -0.19532383649616317],
           [0.9587348295174196, 0.2834839161741208, 0.021549847813578892],
           [-0.4193279877845462, 0.3853075726913716, -0.8220110176191356]]
    mus = [(0.8404300665408297, 0.007942777228410122), (0.625212580034432, 0.003729209534344016),
           (0.6316328489840817, 0.005569086860121789), (0.8051263148614809, 0.005387038208744076)]
    w = [-0.8771942035385734, 0.5123311265162803, 0.972676066885736, 0.03629711807015939,
         0.006292963119792946, 0.004477447996655935]
    cs = tuple(Contact(p, n, "soft", mu, mt) for p, n, (mu, mt) in zip(pos, nrm, mus))
    return build_force_program(WrenchSystem(cs, np.array(w), np.zeros(3), 0.05), "min_norm")


def test_clarabel_early_stop_is_retried_to_a_certified_optimum():
    from graspcli.forces.stacked import solve_batch
    from graspcli.forces.solvers.exact_cone import solve as clarabel

    program = _pinned_min_norm()
    ref, batched = clarabel(program), solve_batch([program])[0]
    assert ref.ok and batched.ok
    optimum = 58.877286102  # certified by the batched kernel's dual; clarabel at 1e-10 agrees to 3e-11
    assert ref.value == pytest.approx(optimum, rel=1e-9)  # clarabel was 3.7e-7 above it
    assert batched.value == pytest.approx(optimum, rel=5e-8)


def test_certificate_bounds_the_true_error_and_rejects_a_non_optimal_point():
    from graspcli.forces import certificates as C
    from graspcli.forces.lmi import reduction as B
    from graspcli.forces.solvers import batched as kernel
    from graspcli.forces.solvers.exact_cone import solve as clarabel

    programs = [p for p in _random_soft_programs(11, 60, "min_normal_sum")]
    (R,) = B.reduce_batch(programs)
    Y, status, _ = B.start_points(R, "batched")
    ok = status == 0
    st = np.full(R.size, -1, dtype=np.int64)
    its = np.zeros(R.size, dtype=np.int64)
    info = np.zeros((R.size, 3))
    duals = np.zeros((R.size, kernel.dual_size(R)))
    kernel.run(R, Y, ok, st, its, info, duals)
    checked = rejected = 0
    for b in np.flatnonzero(ok & (st == 0)):
        ref = clarabel(R.programs[b])
        gap, f = C.certify_socp(R, b, Y[b], duals[b])
        if np.isfinite(gap):
            # weak duality: the bound is never below the true error (up to clarabel's own accuracy)
            assert gap >= (f - ref.value) - 1e-9 * abs(ref.value)
            checked += 1
        if C.certified(gap, f):
            # the same dual does not certify a worse point: move y along ker G by 1e-6 of |f| in value
            y2 = Y[b] + 1e-6 * abs(f) * R.c[b] / float(R.c[b] @ R.c[b])
            gap2, f2 = C.certify_socp(R, b, y2, duals[b])
            assert f2 > f and not C.certified(gap2, f2)
            rejected += 1
    assert checked >= 20 and rejected >= 10
