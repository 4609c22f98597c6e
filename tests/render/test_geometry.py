"""Drawing geometry: what a picture places is what the report and the definitions say.

No matplotlib here: the shapes, cones, arrows and stance numbers are checked
as arrays against their definitions (and against the foundation's own body
models), so a picture cannot look right while placing things wrongly.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspcli.contact.frames import contact_frame
from graspcli.geometry import se3, support
from graspcli.geometry.primitives import Box, Cylinder, Ellipsoid, Sphere, box_faces, from_description
from graspcli.render import geometry as geo
from graspcli.render.cable import CableRig, frame_edges, read_workspace, rig, tensions_of
from graspcli.render.grasp import FORCE_LENGTH, common_scale, grasp_geometry
from graspcli.render.legged import stance
from graspcli.render.scene import ObjectGeometry, ReportContext

from render_fixtures import cable_report, legged_report, planar_legged_report, sampled_report


@pytest.mark.parametrize("mu", [0.2, 0.5, 1.0, 1.7])
def test_cone_vertices_lie_on_the_exact_cone(rng, mu):
    for _ in range(5):
        apex = rng.normal(size=3)
        axis = rng.normal(size=3)
        h = float(rng.uniform(0.01, 0.2))
        tris = geo.cone_polygons(apex, axis, mu, h, n=24)
        assert tris.shape == (24, 3, 3)
        n = axis / np.linalg.norm(axis)
        np.testing.assert_allclose(tris[:, 0], np.broadcast_to(apex, (24, 3)), atol=0)
        d = tris[:, 1:].reshape(-1, 3) - apex
        fn = d @ n
        ft = np.linalg.norm(d - fn[:, None] * n, axis=1)
        np.testing.assert_allclose(fn, h, rtol=1e-12)
        np.testing.assert_allclose(ft, mu * fn, rtol=1e-12)  # on the boundary ‖f_t‖ = mu f_n, not a pyramid
        # the rim closes: consecutive triangles share an edge, the last meets the first
        np.testing.assert_allclose(tris[1:, 1], tris[:-1, 2], atol=1e-15)
        np.testing.assert_allclose(tris[0, 1], tris[-1, 2], atol=1e-12)


def test_planar_wedge_edges_are_at_the_friction_angle():
    w = geo.planar_wedge([0.0, -0.04], [0.0, 1.0], 0.4, 0.02)
    for tip in w[1:]:
        d = tip - w[0]
        assert math.isclose(abs(d[0]) / d[1], 0.4, rel_tol=1e-12)
        assert math.isclose(d[1], 0.02, rel_tol=1e-12)


@pytest.mark.parametrize("shape, body", [
    ({"box": [0.1, 0.06, 0.04]}, Box((0.1, 0.06, 0.04))),
    ({"sphere": 0.05}, Sphere(0.05)),
    ({"cylinder": [0.03, 0.12]}, Cylinder(0.03, 0.12)),
    ({"ellipsoid": [0.05, 0.03, 0.02]}, Ellipsoid((0.05, 0.03, 0.02))),
])
def test_primitive_polygons_lie_on_the_body_surface(shape, body):
    polys = from_description(shape).polygons()
    d = body.surface_distance(polys.reshape(-1, 3))
    # the ellipsoid's closest-point search nudges zero coordinates by 1e-10·a (its docstring)
    assert float(np.max(d)) < 1e-9 * body.diagonal
    b = ObjectGeometry(3, shape=shape).bounds()
    v = polys.reshape(-1, 3)
    np.testing.assert_allclose(v.min(axis=0), b[0], atol=1e-12)
    np.testing.assert_allclose(v.max(axis=0), b[1], atol=1e-12)


def test_unknown_primitive_is_refused():
    with pytest.raises(ValueError, match="expected a box"):
        from_description({"torus": [1, 2]})


def test_box_faces_are_lit_on_both_sides_and_never_black():
    faces = box_faces([1, 1, 1])
    n = geo.polygon_normals(faces)
    np.testing.assert_allclose(np.abs(n).sum(axis=1), 1.0)  # axis-aligned unit normals
    c = geo.shade(n, (0.5, 0.5, 0.5), 0.4)
    np.testing.assert_allclose(geo.shade(-n, (0.5, 0.5, 0.5), 0.4), c)  # winding does not matter
    assert np.all(c[:, :3] >= geo.AMBIENT * 0.5 - 1e-12) and np.all(c[:, 3] == 0.4)


def test_force_scale_is_the_smallest_round_bar_above_the_largest_force(rng):
    for _ in range(200):
        f = 10 ** rng.uniform(-3, 4, size=int(rng.integers(1, 6)))
        per_newton, bar = geo.force_scale(f, 0.04)
        assert bar >= f.max() * (1 - 1e-12)
        mant = bar / 10 ** math.floor(math.log10(bar) + 1e-12)
        assert any(math.isclose(mant, m, rel_tol=1e-9) for m in (1, 2, 5, 10))
        smaller = [m * 10 ** math.floor(math.log10(f.max())) for m in (0.5, 1, 2, 5)]
        assert all(s < bar * (1 - 1e-9) for s in smaller if s < f.max() * (1 - 1e-12))
        assert per_newton * f.max() <= 0.04 * (1 + 1e-12)
    assert geo.force_scale([], 0.05) == (0.05, 1.0)
    assert geo.force_scale([0.0, 0.0], 0.05) == (0.05, 1.0)


def test_grasp_force_arrows_end_at_the_contacts_to_one_scale():
    report = sampled_report(3)
    obj = ObjectGeometry(3, shape=report["object"])
    g = report["grasps"][0]
    gg = grasp_geometry(report, g, obj, [0.006] * 4)
    tails, vecs = gg.force_arrows()
    np.testing.assert_allclose(tails + vecs, gg.positions, atol=1e-15)
    f = np.array(g["forces"]["contact_forces"])
    np.testing.assert_allclose(vecs, gg.metres_per_newton * f)
    assert gg.bar_newtons >= float(np.max(np.linalg.norm(f, axis=1)))
    assert math.isclose(gg.size, math.sqrt(3) * 0.06, rel_tol=1e-12)
    # normals point into the object: a short step along n from the contact is inside the cube
    inside = gg.positions + 1e-3 * gg.normals
    assert np.all(np.abs(inside) < 0.03)
    # cones open out of the object, along −n
    for cone, p, n in zip(gg.cones(), gg.positions, gg.normals):
        assert np.all((cone[:, 1:].reshape(-1, 3) - p) @ n < 0)
    # fingertips touch the object at the contact from outside
    box = Box((0.06, 0.06, 0.06))
    for (centre, r), p in zip(gg.fingertips(), gg.positions):
        assert math.isclose(float(box.surface_distance(centre[None, :])[0]), r, rel_tol=1e-12)
        assert math.isclose(float(np.linalg.norm(centre - p)), r, rel_tol=1e-12)
    # a common scale keeps each grasp's arrows proportional to its forces
    ggs = common_scale([grasp_geometry(report, e, obj) for e in report["grasps"]])
    assert len({gg.metres_per_newton for gg in ggs}) == 1
    fmax = max(float(np.max(np.linalg.norm(e["forces"]["contact_forces"], axis=1))) for e in report["grasps"])
    assert ggs[0].metres_per_newton * fmax <= FORCE_LENGTH * ggs[0].size * (1 + 1e-12)


def test_grasp_without_a_force_solution_draws_no_force_arrows():
    report = sampled_report(2)
    g = dict(report["grasps"][0])
    g["forces"] = {"status": "infeasible", "objective": "min_normal_sum", "value": None}
    gg = grasp_geometry(report, g, ObjectGeometry(3))
    assert gg.forces is None and gg.force_arrows()[0].shape == (0, 3)
    assert gg.size > 0  # sized from the contacts when the object is unknown
    with pytest.raises(ValueError, match="no contacts"):
        grasp_geometry(report, {"contacts": []}, ObjectGeometry(3))


def test_convex_hull_and_polygon_margin():
    # pictures use the support polygon of geometry.support, the one that writes the report
    square = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1], [0, 0], [1, 0]], dtype=float)
    hull = support.convex_hull_2d(square)
    assert sorted(hull) == [0, 1, 2, 3]
    poly = square[hull]
    area = 0.5 * float(np.dot(poly[:, 0], np.roll(poly[:, 1], -1)) - np.dot(poly[:, 1], np.roll(poly[:, 0], -1)))
    assert area > 0  # counter-clockwise
    assert math.isclose(support.polygon_margin([0.2, 0.5], poly), 0.5)
    assert math.isclose(support.polygon_margin([3.0, 0.0], poly), -2.0)
    assert math.isclose(support.polygon_margin([4.0, 5.0], poly), -5.0)
    line = support.convex_hull_2d([[0, 0], [1, 1], [2, 2]])
    assert sorted(line) == [0, 2]
    assert math.isclose(support.polygon_margin([1, 1], [[0, 0], [2, 0]]), -1.0)


def test_ground_basis_is_orthonormal_and_perpendicular_to_gravity(rng):
    # the contract's frame rule about the up direction: t1 = x × z = −y, t2 = x
    np.testing.assert_allclose(support.ground_basis([0, 0, -9.81]).T, [[0, -1, 0], [1, 0, 0]])
    for _ in range(20):
        g = rng.normal(size=3)
        B = support.ground_basis(g).T
        np.testing.assert_allclose(B @ B.T, np.eye(2), atol=1e-12)
        np.testing.assert_allclose(B @ g, 0.0, atol=1e-12)


def test_rpy_is_fixed_axis_xyz(rng):
    for _ in range(20):
        rpy = rng.uniform(-math.pi, math.pi, size=3)
        np.testing.assert_allclose(se3.rpy_matrix(rpy), Rotation.from_euler("xyz", rpy).as_matrix(), atol=1e-12)


def test_contact_frame_is_the_cone_frame():
    # the cone is built in the contract's contact frame: its first rim point is along n + mu t1
    n = np.array([0.3, -0.2, 0.9])
    R = contact_frame(n)
    tri = geo.cone_polygons(np.zeros(3), n, 0.5, 1.0, n=8)
    np.testing.assert_allclose(tri[0, 1], R[:, 2] + 0.5 * R[:, 0], atol=1e-12)


def _ctx(report: dict, folder: Path = Path(".")) -> ReportContext:
    return ReportContext(folder / f"{report['name']}.report.json", report)


def test_stance_margin_and_polygon():
    st = stance(_ctx(legged_report()))
    assert math.isclose(st.margin(), 0.14, rel_tol=1e-12)  # COM (0.03, 0.01) in a 0.4 x 0.3 rectangle
    np.testing.assert_allclose(st.com_projection(), [0.03, 0.01, 0.0], atol=1e-15)
    assert sorted(st.hull.tolist()) == [0, 1, 2, 3]
    np.testing.assert_allclose(st.forces, legged_report()["forces"]["foot_forces"])
    tipping = stance(_ctx(legged_report(com=(0.35, 0.0, 0.3), name="tip")))
    assert math.isclose(tipping.margin(), -0.15, rel_tol=1e-12)
    assert tipping.forces is None  # infeasible: no foot forces to draw
    # the report's own support polygon (names, in either orientation) is used as given
    r = legged_report()
    r["support_polygon"] = ["FL", "FR", "HR", "HL"]  # clockwise seen from above
    st2 = stance(_ctx(r))
    assert math.isclose(st2.margin(), 0.14, rel_tol=1e-12)
    planar = stance(_ctx(planar_legged_report()))
    assert math.isclose(planar.margin(), 0.13, rel_tol=1e-12)


def test_stance_from_the_spec_when_the_report_leaves_geometry_out():
    r = legged_report()
    spec = {"feet": r.pop("feet"), "body": {"mass": 12.0, "center_of_mass": r.pop("center_of_mass")}}
    r.pop("gravity")
    ctx = _ctx(r)
    ctx.raw_spec = spec
    st = stance(ctx)
    assert math.isclose(st.margin(), 0.14, rel_tol=1e-12)
    np.testing.assert_allclose(st.gravity, [0, 0, -9.81])
    with pytest.raises(ValueError, match="no feet"):
        stance(_ctx({"name": "x", "forces": {}}))


def test_cable_rig_geometry_and_relative_tension():
    report, _ = cable_report(grid=2)
    rg = rig(_ctx(report))
    np.testing.assert_allclose(rg.attachments[0], [-0.1, -0.1, 1.05])
    rel = rg.relative_tension()
    np.testing.assert_allclose(rel, (rg.tensions - 5.0) / 55.0)
    assert np.all(rel >= -1e-12) and np.all(rel <= 1 + 1e-12)
    assert len(frame_edges(rg.anchors)) == 12
    # tensions may sit at the top level (contract wording) or in the forces block
    top = dict(report, tensions=report["forces"]["tensions"])
    top["forces"] = {k: v for k, v in report["forces"].items() if k != "tensions"}
    assert tensions_of(top) == report["forces"]["tensions"]
    # the pose's rotation moves the attachments
    turned = dict(report, pose={"position": [0, 0, 1], "rpy": [0, 0, math.pi / 2]})
    np.testing.assert_allclose(rig(_ctx(turned)).attachments[0], [0.1, -0.1, 1.05], atol=1e-12)
    unbounded = CableRig(("a", "b"), np.zeros((2, 3)), np.zeros((2, 3)), np.array([0.0, 0.0]),
                         np.array([np.inf, np.inf]), np.array([2.0, 4.0]), np.zeros(3))
    np.testing.assert_allclose(unbounded.relative_tension(), [0.5, 1.0])


def test_workspace_table_is_read_and_checked(tmp_path):
    p = tmp_path / "w.csv"
    p.write_text("x,y,z,feasible,status,tension_margin\n0,0,1,true,optimal,3.5\n0,1,1,false,infeasible,\n")
    scan = read_workspace(p, 3)
    assert scan.feasible.tolist() == [True, False] and scan.margin_column == "tension_margin"
    assert scan.margin[0] == 3.5 and np.isnan(scan.margin[1])
    p.write_text("x,y,feasible\n0,0,true\n")
    with pytest.raises(ValueError, match="missing column"):
        read_workspace(p, 3)
    p.write_text("x,y,feasible,margin_n\n0,0,maybe,1\n")
    with pytest.raises(ValueError, match="line 2"):
        read_workspace(p, 2)


def test_mesh_clustering_keeps_the_surface_and_its_winding():
    import trimesh

    ball = trimesh.creation.icosphere(subdivisions=5, radius=1.0)  # 20,480 faces
    v, f = geo.drawable_mesh(ball.vertices, ball.faces, 1500)
    assert 200 < len(f) <= 1500
    assert f.min() >= 0 and f.max() < len(v)
    r = np.linalg.norm(v, axis=1)
    assert r.max() <= 1.0 + 1e-12 and r.min() > 0.9  # merged vertices stay near the surface
    tri = v[f]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    outward = np.einsum("ij,ij->i", normals, tri.mean(axis=1)) > 0
    assert outward.mean() > 0.97  # winding kept: the icosphere's faces point out
    same = geo.drawable_mesh(ball.vertices, ball.faces, 10**6)
    assert same[1] is not None and len(same[1]) == len(ball.faces)  # small enough: untouched
