"""``graspcli render`` and ``--render``: files written, exit status, problems on stderr."""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.render import RenderOptions, render_paths

from conftest import ROOT, SPECS
from render_fixtures import sampled_report, write_report


def run(args, cwd: Path = ROOT):
    import os

    old = os.getcwd()
    os.chdir(cwd)
    try:
        return CliRunner().invoke(app, [str(a) for a in args])
    finally:
        os.chdir(old)


def test_analyze_with_render_draws_every_report_and_the_page(tmp_path):
    out = tmp_path / "out"
    r = run(["analyze", "specs/mls-soft-box.yaml", "specs/planar-disk-three-point.yaml", "-o", out, "--render"])
    assert r.exit_code == 0, r.output
    assert (out / "mls-soft-box.grasp.png").is_file() and (out / "planar-disk-three-point.grasp.png").is_file()
    assert (out / "index.html").is_file()
    assert "graspcli render: 2 reports, 0 not drawn" in r.output


def test_optimize_with_render(tmp_path):
    out = tmp_path / "out"
    r = run(["optimize", "specs/cube-four-point.yaml", "-o", out, "--render", "-q"])
    assert r.exit_code == 0, r.output
    assert (out / "cube-four-point.grasp.png").is_file()
    page = (out / "index.html").read_text()
    assert "cube-four-point.grasp.png" in page and "optimal" in page


def test_render_needs_json_reports(tmp_path):
    r = run(["analyze", SPECS / "mls-soft-box.yaml", "-o", tmp_path, "--format", "csv", "--render"])
    assert r.exit_code == 0
    assert "--render draws from JSON reports" in r.output
    assert not list(tmp_path.glob("*.png"))


def test_render_command_exit_status_and_problems(tmp_path):
    out = tmp_path / "out"
    assert run(["analyze", "specs/antipodal-point.yaml", "-o", out, "-q"]).exit_code == 0
    (tmp_path / "notes.json").write_text(json.dumps({"hello": 1}))
    empty = tmp_path / "empty"
    empty.mkdir()
    r = run(["render", out / "antipodal-point.report.json", tmp_path / "notes.json", tmp_path / "nowhere", empty])
    assert r.exit_code == 2
    lines = r.output.splitlines()
    assert any("notes.json: format: not a graspcli report" in line for line in lines)
    assert any("nowhere: no such file or folder" in line for line in lines)
    assert any("empty: no *.report.json in this folder" in line for line in lines)
    assert (out / "antipodal-point.grasp.png").is_file()  # the good report is still drawn
    assert (out / "index.html").is_file()


def test_render_refuses_a_report_of_another_format_version(tmp_path):
    """A future report version was drawn as if it were this one's, without a word."""
    out = tmp_path / "out"
    assert run(["analyze", "specs/antipodal-point.yaml", "-o", out, "-q"]).exit_code == 0
    report = json.loads((out / "antipodal-point.report.json").read_text())
    report["format"] = "graspcli-report/2"
    (tmp_path / "future.report.json").write_text(json.dumps(report))
    r = run(["render", tmp_path / "future.report.json"])
    assert r.exit_code == 2
    assert f"{tmp_path / 'future.report.json'}: format: a report of another format version ('graspcli-report/2')" in r.output
    assert not list(tmp_path.glob("future*.png"))


@pytest.mark.skipif(sys.platform == "win32", reason="runs are not locked where fcntl is missing")
def test_render_into_a_folder_a_run_is_writing_into_is_refused(tmp_path):
    # render -o copied its reports over those of the run writing there
    from graspcli.batch.lock import output_lock

    out = tmp_path / "out"
    assert run(["analyze", "specs/antipodal-point.yaml", "-o", out, "-q"]).exit_code == 0
    busy = tmp_path / "busy"
    with output_lock(busy):
        r = run(["render", out, "-o", busy])
    assert r.exit_code == 2 and "another graspcli run is writing to this folder" in r.output, r.output
    assert list(busy.iterdir()) == []  # no copy made (the lock file goes with its holder)
    r = run(["render", out, "-o", busy, "-q"])
    assert r.exit_code == 0 and (busy / "antipodal-point.grasp.png").is_file(), r.output


def test_a_report_that_cannot_be_drawn_fails_alone(tmp_path):
    out = tmp_path / "out"
    assert run(["analyze", "specs/mls-soft-box.yaml", "-o", out, "-q"]).exit_code == 0
    bad = json.loads((out / "mls-soft-box.report.json").read_text())
    bad["name"] = "bad"
    bad["grasps"][0]["contacts"][0]["normal"] = [0.0, 0.0, 0.0]  # no direction to draw
    (out / "bad.report.json").write_text(json.dumps(bad))
    r = run(["render", out])
    assert r.exit_code == 1, r.output
    assert any(line.startswith(f"{out / 'bad.report.json'}: cannot draw") for line in r.output.splitlines())
    assert (out / "mls-soft-box.grasp.png").is_file() and not (out / "bad.grasp.png").exists()


def test_pictures_that_no_longer_apply_are_removed(tmp_path):
    report = sampled_report(3)
    path = write_report(tmp_path, report)
    assert render_paths([path]).exit_code == 0
    assert {p.name for p in tmp_path.glob("*.png")} == {"cube-sampled.grasp.png", "cube-sampled.quality.png",
                                                        "cube-sampled.grasps.png"}
    report["grasps"] = report["grasps"][:1]
    write_report(tmp_path, report)
    assert render_paths([tmp_path]).exit_code == 0
    assert {p.name for p in tmp_path.glob("*.png")} == {"cube-sampled.grasp.png"}
    assert "quality.png" not in (tmp_path / "index.html").read_text()


def test_worker_processes_draw_the_same_pictures(tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    assert run(["analyze", "specs/mls-soft-box.yaml", "specs/antipodal-point.yaml", "-o", one, "-q"]).exit_code == 0
    shutil.copytree(one, two)
    r = run(["render", one, "-q"])
    assert r.exit_code == 0 and r.output == ""
    assert run(["render", two, "--jobs", "2", "-q"]).exit_code == 0
    for p in one.glob("*.png"):
        assert p.read_bytes() == (two / p.name).read_bytes()


def test_help_validate_and_analyze_never_import_matplotlib(tmp_path):
    code = (
        "import sys\n"
        "from graspcli.cli.app import app\n"
        "spec, out = sys.argv[1:]\n"
        "for argv in (['--help'], ['render', '--help'], ['validate', spec], ['analyze', spec, '-o', out, '-q']):\n"
        "    try:\n"
        "        app(argv)\n"
        "    except SystemExit as e:\n"
        "        assert e.code == 0, (argv, e.code)\n"
        # (a bare mpl_toolkits namespace may be imported at start-up by an installed .pth file)
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('matplotlib', 'PIL') or m.startswith('mpl_toolkits.')))\n"
    )
    out = subprocess.run([sys.executable, "-c", code, str(SPECS / "mls-soft-box.yaml"), str(tmp_path)],
                         capture_output=True, text=True, cwd=ROOT, check=True)
    assert (tmp_path / "mls-soft-box.report.json").is_file()
    assert out.stdout.strip().splitlines()[-1] == "[]"


def test_render_options_are_applied(tmp_path):
    path = write_report(tmp_path, sampled_report(6))
    result = render_paths([path], RenderOptions(max_grasps=2, index=False))
    assert result.exit_code == 0 and result.indexes == ()
    assert not (tmp_path / "index.html").exists()
    import matplotlib.image as mpimg

    h = mpimg.imread(str(tmp_path / "cube-sampled.grasps.png")).shape[0]
    assert h == 70 + 300  # two grasps: one row of small multiples
