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
=================  ======  =====================================================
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


OBJECTS = {
    "box.stl": box,
    "cylinder.obj": cylinder,
    "mug.ply": mug,
    "torus.off": torus,
    "polyhedron.glb": polyhedron,
    "bracket_mm.stl": bracket_mm,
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


def main(argv: list[str]) -> int:
    out = Path(argv[1]) if len(argv) > 1 else Path(__file__).resolve().parent.parent / "meshes"
    for name, mesh in build(out).items():
        print(f"{out / name}: {len(mesh.faces)} faces, volume {mesh.volume:.6g}, watertight {mesh.is_watertight}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
