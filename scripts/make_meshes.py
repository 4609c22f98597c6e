#!/usr/bin/env python3
"""Generate the objects in ``meshes/`` (run from anywhere; deterministic).

    python scripts/make_meshes.py [OUT_DIR]

Every object is built from closed primitives and, where it needs booleans
(mug, bracket), the ``manifold3d`` engine of trimesh (``pip install
"graspcli[meshes]"``), so every file is watertight with outward normals.
Sizes are in metres except ``bracket_mm.stl``, which is in millimetres (load it
with ``object.scale: 0.001``). Together the files cover STL, OBJ, PLY, OFF and
GLB.

=================  ======  =====================================================
file               format  object
=================  ======  =====================================================
box.stl            STL     box 0.10 × 0.06 × 0.04 m
cylinder.obj       OBJ     cylinder r = 0.03 m, h = 0.12 m, 64 sides
mug.ply            PLY     mug with handle (non-convex, genus 1), ~10k faces
torus.off          OFF     torus R = 0.04 m, r = 0.012 m
polyhedron.glb     GLB     convex polyhedron: hull of 40 seeded points on an ellipsoid
bracket_mm.stl     STL     L-bracket 60 × 40 × 50 mm, 4 mm thick, two holes (non-convex)
pieces_mm.obj      OBJ     three overlapping convex pieces, NOT merged (a convex
                           decomposition as robotics datasets ship them), in mm
pieces.urdf        URDF    an object whose collision mesh is pieces_mm.obj at
                           ``<mesh scale="0.001 0.001 0.001">``
=================  ======  =====================================================

``pieces_mm.obj`` is two boxes and a 64-sided cylinder written as one file
without a boolean union, so part of its triangle area lies inside the solid:
:func:`pieces_internal_area_mm2` is that area in closed form (the tests check
the loader's union against it).
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import trimesh


def box() -> trimesh.Trimesh:
    return trimesh.creation.box(extents=(0.10, 0.06, 0.04))


def cylinder() -> trimesh.Trimesh:
    return trimesh.creation.cylinder(radius=0.03, height=0.12, sections=64)


def mug() -> trimesh.Trimesh:
    """Cup (outer r 40 mm, height 100 mm, wall 5 mm, floor 6 mm) with a ring handle."""
    r_out, height, wall, floor = 0.040, 0.100, 0.005, 0.006
    outer = trimesh.creation.cylinder(radius=r_out, height=height, sections=256)
    outer.apply_translation((0, 0, height / 2))
    cavity = trimesh.creation.cylinder(radius=r_out - wall, height=height, sections=256)
    cavity.apply_translation((0, 0, floor + height / 2))
    handle = trimesh.creation.torus(major_radius=0.030, minor_radius=0.007, major_sections=192, minor_sections=40)
    handle.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (1, 0, 0)))  # ring in the x-z plane
    handle.apply_translation((r_out, 0, height / 2))
    body = trimesh.boolean.union([outer, handle], engine="manifold")
    return trimesh.boolean.difference([body, cavity], engine="manifold")


def torus() -> trimesh.Trimesh:
    return trimesh.creation.torus(major_radius=0.04, minor_radius=0.012, major_sections=64, minor_sections=32)


def polyhedron() -> trimesh.Trimesh:
    rng = np.random.default_rng(6)
    d = rng.normal(size=(40, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return trimesh.convex.convex_hull(d * np.array([0.045, 0.035, 0.03]))


def bracket_mm() -> trimesh.Trimesh:
    """L-bracket in millimetres: a 60 × 40 base and a 50 mm upright, 4 mm plate, two 8 mm holes."""
    t = 4.0
    base = trimesh.creation.box(extents=(60.0, 40.0, t))
    base.apply_translation((30.0, 20.0, t / 2))
    upright = trimesh.creation.box(extents=(t, 40.0, 50.0))
    upright.apply_translation((t / 2, 20.0, 25.0))
    rib = trimesh.creation.box(extents=(20.0, 4.0, 20.0))  # gusset joining the two plates
    rib.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 4, (0, 1, 0), point=(0, 0, 0)))
    rib.apply_translation((t, 20.0, t))
    hole_base = trimesh.creation.cylinder(radius=4.0, height=3 * t, sections=48)
    hole_base.apply_translation((42.0, 20.0, t / 2))
    hole_up = trimesh.creation.cylinder(radius=4.0, height=3 * t, sections=48)
    hole_up.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (0, 1, 0)))
    hole_up.apply_translation((t / 2, 20.0, 36.0))
    solid = trimesh.boolean.union([base, upright, rib], engine="manifold")
    solid = trimesh.boolean.difference([solid, hole_base, hole_up], engine="manifold")
    solid.apply_translation(-solid.bounds.mean(axis=0))  # centred on its bounding box
    return solid


#: The pieces of ``pieces_mm.obj`` [mm]: (kind, size, centre).
PIECES = (
    ("box", (80.0, 40.0, 40.0), (0.0, 0.0, 0.0)),     # x ∈ [−40, 40], y ∈ [−20, 20], z ∈ [−20, 20]
    ("box", (30.0, 80.0, 30.0), (20.0, 0.0, 0.0)),    # x ∈ [5, 35], y ∈ [−40, 40], z ∈ [−15, 15]
    ("cylinder", (10.0, 50.0), (-25.0, 0.0, 15.0)),   # r 10, z ∈ [−10, 40], crosses the first box's top
)
PIECE_SECTIONS = 64


def pieces_parts() -> list[trimesh.Trimesh]:
    """The closed convex pieces of ``pieces_mm.obj`` [mm], each on its own vertices."""
    out = []
    for kind, size, centre in PIECES:
        m = (trimesh.creation.box(extents=size) if kind == "box"
             else trimesh.creation.cylinder(radius=size[0], height=size[1], sections=PIECE_SECTIONS))
        m.apply_translation(centre)
        out.append(m)
    return out


def pieces_mm() -> trimesh.Trimesh:
    """The pieces concatenated, not merged: every piece's faces, internal ones included."""
    return trimesh.util.concatenate(pieces_parts())


def pieces_internal_area_mm2() -> float:
    """Triangle area of ``pieces_mm.obj`` inside the solid [mm²], in closed form.

    The second box and the cylinder are apart; each meets the first box only.
    First box inside the second: its y = ±20 faces over x ∈ [5, 35], z ∈ [−15, 15].
    Second box inside the first: its x = 5, 35 faces over |y| ≤ 20, |z| ≤ 15 and its
    z = ±15 faces over x ∈ [5, 35], |y| ≤ 20. First box's top (z = 20) inside the
    cylinder: one polygon; the cylinder inside the first box: its bottom polygon
    (z = −10) and its side from z = −10 to 20.
    """
    n, r = PIECE_SECTIONS, 10.0
    polygon = 0.5 * n * r * r * np.sin(2.0 * np.pi / n)
    perimeter = 2.0 * n * r * np.sin(np.pi / n)
    first_in_second = 2 * 30.0 * 30.0
    second_in_first = 2 * 40.0 * 30.0 + 2 * 30.0 * 40.0
    return float(first_in_second + second_in_first + 2.0 * polygon + perimeter * 30.0)


URDF_OBJECT = """<?xml version="1.0"?>
<robot name="pieces">
  <link name="base_link">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
    <visual>
      <geometry><mesh filename="pieces_mm.obj" scale="0.001 0.001 0.001"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="pieces_mm.obj" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
</robot>
"""


OBJECTS = {
    "box.stl": box,
    "cylinder.obj": cylinder,
    "mug.ply": mug,
    "torus.off": torus,
    "polyhedron.glb": polyhedron,
    "bracket_mm.stl": bracket_mm,
}

#: Test fixtures of real-style input (not single closed bodies), written beside the objects.
FIXTURES = {
    "pieces_mm.obj": pieces_mm,
}


def build(out: Path) -> dict[str, trimesh.Trimesh]:
    """Write every object to ``out``; return the meshes by file name."""
    out.mkdir(parents=True, exist_ok=True)
    made = {}
    for name, make in OBJECTS.items():
        mesh = make()
        if not mesh.is_watertight or mesh.volume <= 0:
            raise RuntimeError(f"{name}: generated mesh is not a closed outward-wound solid")
        mesh.export(out / name)
        made[name] = mesh
    return made


def build_fixtures(out: Path) -> dict[str, trimesh.Trimesh]:
    """Write the multi-piece fixture and its URDF to ``out``; return the meshes by file name."""
    out.mkdir(parents=True, exist_ok=True)
    made = {}
    for name, make in FIXTURES.items():
        mesh = make()
        mesh.export(out / name)
        made[name] = mesh
    (out / "pieces.urdf").write_text(URDF_OBJECT)
    return made


def main(argv: list[str]) -> int:
    out = Path(argv[1]) if len(argv) > 1 else Path(__file__).resolve().parent.parent / "meshes"
    for name, mesh in {**build(out), **build_fixtures(out)}.items():
        print(f"{out / name}: {len(mesh.faces)} faces, volume {mesh.volume:.6g}, watertight {mesh.is_watertight}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
