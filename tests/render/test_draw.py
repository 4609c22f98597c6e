"""Pictures: every kind renders, at its fixed size, not blank, deterministically, and one
grasp picture matches a stored reference image within a tolerance.

The grasp pictures are drawn from the shipped specs' reports (run here); the
batch, legged and cable pictures from hand-made reports after CONTRACT §4
(``render_fixtures``), whose numbers come from the project's force programs.
"""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from graspcli.batch import RunOptions, run_batch
from graspcli.render import RenderOptions, render_paths, render_report

from conftest import DATA, ROOT
from render_fixtures import (cable_report, legged_report, planar_cable_report, planar_legged_report, sampled_report,
                             write_report)

REFERENCE = DATA / "render" / "mls-soft-box.grasp.png"
#: The matplotlib release (major.minor) the reference was drawn with. Releases
#: differ in 3-D projection, layout and text rasterisation by far more than any
#: tolerance that still catches a broken picture (3.7 against 3.11: RMS 25), so
#: the comparison runs on the reference's release only. To redraw it:
#:   graspcli analyze specs/mls-soft-box.yaml -o /tmp/ref && graspcli render /tmp/ref
#:   cp /tmp/ref/mls-soft-box.grasp.png tests/data/render/   (and update this constant)
REFERENCE_MATPLOTLIB = "3.11"
#: RMS difference allowed against the stored picture, on 0–255 pixel values.
#: Within one release and build the picture is byte-identical; 1 leaves room for
#: another FreeType build's antialiasing, while markers 10 % larger already give
#: RMS 2 and another grasp of the same layout RMS > 10 (test_the_comparison_can_fail).
REFERENCE_TOL = 1.0

SHIPPED = ["mls-soft-box", "cylinder-three-soft", "planar-disk-three-point", "mesh-box-frictionless"]


def _png(path: Path) -> np.ndarray:
    import matplotlib.image as mpimg

    return mpimg.imread(str(path))


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    """Reports of four shipped specs (analyze) plus hand-made multi-grasp, legged and cable reports, rendered."""
    import os

    out = tmp_path_factory.mktemp("render")
    cwd = os.getcwd()
    os.chdir(ROOT)  # reports name their specs as given: relative to the project, like a user's run
    try:
        result = run_batch([f"specs/{n}.yaml" for n in SHIPPED], RunOptions(command="analyze", out_dir=out))
        assert result.exit_code == 0
        write_report(out, sampled_report(9))
        write_report(out, legged_report())
        write_report(out, planar_legged_report())
        report, rows = cable_report(grid=4)
        write_report(out, report, {"workspace": rows})
        report, rows = planar_cable_report()
        write_report(out, report, {"workspace": rows})
        rendered = render_paths([out], RenderOptions(max_grasps=8))
    finally:
        os.chdir(cwd)
    assert rendered.exit_code == 0, [o.lines for o in rendered.outcomes]
    return out


EXPECTED = {
    # picture: (width, height) [px]
    "mls-soft-box.grasp.png": (1200, 900),
    "cylinder-three-soft.grasp.png": (1200, 900),
    "planar-disk-three-point.grasp.png": (1200, 900),
    "mesh-box-frictionless.grasp.png": (1200, 900),
    "cube-sampled.grasp.png": (1200, 900),
    "cube-sampled.quality.png": (1200, 70 + 2 * 330),  # five metrics and the funnel: two rows of three
    "cube-sampled.grasps.png": (1200, 70 + 2 * 300),  # eight grasps: two rows of four
    "quadruped-stand.legged.png": (1200, 700),
    "planar-biped.legged.png": (1200, 700),
    "eight-cable.cable.png": (1200, 700),
    "eight-cable.workspace.png": (1200, 700),
    "planar-four-cable.cable.png": (1200, 700),
    "planar-four-cable.workspace.png": (1200, 700),
}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_picture_has_its_size_and_is_not_blank(folder, name):
    img = _png(folder / name)
    h, w = img.shape[:2]
    assert (w, h) == EXPECTED[name]
    rgb = img[..., :3]
    ink = np.any(rgb < 0.9, axis=-1).mean()  # share of pixels that are not (near) white
    assert ink > 0.02, f"{name}: only {ink:.1%} of the picture is drawn"
    q = (rgb * 255).astype(np.int64)
    colours = len(np.unique(q[..., 0] << 16 | q[..., 1] << 8 | q[..., 2]))
    assert colours > 50, f"{name}: {colours} colours: shading, cones and arrows are missing"


def test_every_report_got_its_pictures_and_nothing_else(folder):
    pngs = sorted(p.name for p in folder.glob("*.png"))
    assert pngs == sorted(EXPECTED)


def test_force_arrows_and_cones_are_drawn_in_their_colours(folder):
    # the red of the contact forces and the orange of the cones are on the picture
    from graspcli.render.draw import COLORS

    img = _png(folder / "mls-soft-box.grasp.png")[..., :3]
    for kind in ("force", "normal"):
        near = np.all(np.abs(img - np.array(COLORS[kind])) < 0.06, axis=-1).sum()
        assert near > 200, f"{kind}: {near} pixels"
    # a translucent orange cone over white is lighter orange: red well above blue
    orange = ((img[..., 0] - img[..., 2]) > 0.25) & (img[..., 1] > 0.55)
    assert orange.sum() > 500


def test_same_report_same_bytes(folder, tmp_path):
    for name in ("mls-soft-box", "eight-cable"):
        for f in folder.glob(f"{name}.*"):
            shutil.copy(f, tmp_path / f.name)
    import os

    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        for name in ("mls-soft-box", "eight-cable"):
            o = render_report(tmp_path / f"{name}.report.json")
            assert o.state == "ok"
            for f in o.files:
                assert Path(f).read_bytes() == (folder / Path(f).name).read_bytes(), f
    finally:
        os.chdir(cwd)


def test_grasp_picture_matches_the_stored_reference(folder, tmp_path):
    import matplotlib
    from matplotlib.testing.compare import compare_images

    release = ".".join(matplotlib.__version__.split(".")[:2])
    if release != REFERENCE_MATPLOTLIB:
        pytest.skip(f"reference drawn with matplotlib {REFERENCE_MATPLOTLIB}, installed {matplotlib.__version__}")

    actual = tmp_path / "actual.png"
    shutil.copy(folder / "mls-soft-box.grasp.png", actual)
    assert compare_images(str(REFERENCE), str(actual), tol=REFERENCE_TOL) is None


def test_the_comparison_can_fail(folder, tmp_path):
    # another grasp of the same layout is far outside the tolerance: the reference test can fail
    from matplotlib.testing.compare import compare_images

    other = tmp_path / "other.png"
    shutil.copy(folder / "cylinder-three-soft.grasp.png", other)
    msg = compare_images(str(REFERENCE), str(other), tol=REFERENCE_TOL)
    assert msg is not None and "RMS" in msg


def test_png_carries_no_version_or_date(folder):
    data = (folder / "mls-soft-box.grasp.png").read_bytes()
    assert b"matplotlib" not in data.lower() and b"tIME" not in data


def test_missing_spec_draws_primitives_from_the_report(folder, tmp_path, monkeypatch):
    # a report moved away from its spec still draws its (primitive) object; a mesh needs the spec
    for name in ("mls-soft-box", "mesh-box-frictionless"):
        shutil.copy(folder / f"{name}.report.json", tmp_path)
    monkeypatch.chdir(tmp_path)
    o = render_report(tmp_path / "mls-soft-box.report.json")
    assert o.state == "ok" and any("not found" in line for line in o.lines)
    o = render_report(tmp_path / "mesh-box-frictionless.report.json")
    assert o.state == "ok" and any("mesh" in line and "spec" in line for line in o.lines)
    assert (tmp_path / "mesh-box-frictionless.grasp.png").is_file()
