"""One option set across the commands; spec arguments as files, folders or ``-``; help like a manual page."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.cli.inputs import expand_specs, folder_specs

from conftest import ROOT, SPECS, load_report

runner = CliRunner()

#: command → the shared options it must take (each defined once in graspcli.cli.options)
SHARED = {
    "analyze": ("-o, --out DIR", "--stdout", "-j, --jobs N", "-q, --quiet", "--debug", "--seed S", "--format", "--render"),
    "optimize": ("-o, --out DIR", "--stdout", "-j, --jobs N", "-q, --quiet", "--debug", "--seed S", "--format", "--render"),
    "kinematics": ("-o, --out DIR", "--stdout", "-j, --jobs N", "-q, --quiet", "--debug", "--seed S", "--format", "--render"),
    "validate": ("-j, --jobs N", "-q, --quiet", "--debug"),
    "render": ("-o, --out DIR", "-j, --jobs N", "-q, --quiet", "--debug"),
    "merge": ("-o, --out DIR", "-q, --quiet"),
}
USAGE = {"analyze": "SPEC...", "optimize": "SPEC...", "kinematics": "SPEC...", "validate": "SPEC...",
         "render": "PATH...", "merge": "DIR...", "schema": "spec|hand|report|columns",
         "list": "metrics|objectives|methods|models|hands|shapes"}


@pytest.mark.parametrize("command", sorted(USAGE))
def test_help_reads_like_a_manual_page(command):
    r = runner.invoke(app, [command, "--help"], terminal_width=200)
    assert r.exit_code == 0, r.output
    usage = r.output.splitlines()[0]
    assert usage.endswith(f"[OPTIONS] {USAGE[command]}"), usage
    assert "<list[" not in r.output and "{" not in usage
    for option in SHARED.get(command, ()):
        assert option in r.output, (command, option)


def test_version_and_completion_options():
    r = runner.invoke(app, ["--version"])
    assert r.exit_code == 0 and r.output.startswith("graspcli ")
    r = runner.invoke(app, ["--help"])
    assert "--install-completion" in r.output and "--show-completion" in r.output
    for command in ("analyze", "optimize", "validate", "kinematics", "merge", "render", "schema", "list"):
        assert command in r.output


def test_help_and_usage_errors_import_no_numpy():
    # (typer itself imports pydantic when it parses a subcommand's parameters)
    code = ("import sys\nfrom graspcli.cli.app import app\n"
            "for argv in (['--help'], ['analyze', '--help'], ['list', '--help'], ['schema', '--help'], ['analyze']):\n"
            "    try:\n        app(argv)\n    except SystemExit:\n        pass\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('numpy', 'scipy')))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip().splitlines()[-1] == "[]"


def test_a_second_run_over_a_folder_that_holds_its_outputs_reads_only_the_specs(tmp_path):
    # the first run's NAME.profile.yaml sorted first, was read as a spec, claimed the report name and
    # got the real spec refused (exit 2, 0 ok)
    import shutil

    specs = tmp_path / "specs"
    specs.mkdir()
    shutil.copy(SPECS / "mls-scara-box.yaml", specs / "z-scara.yaml")
    shutil.copytree(ROOT / "hands", tmp_path / "hands")
    out = specs / "out"
    for _ in range(2):
        r = runner.invoke(app, ["analyze", str(specs), "-o", str(out)])
        assert r.exit_code == 0 and "1 ok, 0 invalid" in r.output, r.output
    assert (out / "mls-scara-box.profile.yaml").is_file()
    for command in (["validate", str(specs)], ["analyze", str(specs), "-o", str(tmp_path / "elsewhere"), "-q"]):
        r = runner.invoke(app, command)  # the profile is left out by its first line, whatever -o is
        assert r.exit_code == 0, r.output


def test_folders_leave_out_the_output_folder_and_written_profiles_only(tmp_path):
    from graspcli.cli.inputs import PROFILE_HEAD
    from graspcli.systems.hand_grasp import PROFILE_FORMAT

    assert PROFILE_FORMAT.encode().startswith(PROFILE_HEAD[len(b"format: "):])
    for rel, text in (("a.yaml", ""), ("out/b.yaml", ""), ("c.profile.yaml", f"format: {PROFILE_FORMAT}\n"),
                      ("d.profile.yaml", "name: mine\n")):  # a spec of the user's that happens to end so
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    got = [p.relative_to(tmp_path).as_posix() for p in folder_specs(tmp_path, skip=tmp_path / "out")]
    assert got == ["a.yaml", "d.profile.yaml"]
    assert [p.relative_to(tmp_path).as_posix() for p in folder_specs(tmp_path)] == ["a.yaml", "d.profile.yaml",
                                                                                   "out/b.yaml"]


def test_a_folder_stands_for_its_yaml_files_recursively_in_sorted_order(tmp_path):
    for rel in ("b.yaml", "a/z.yml", "a/c.yaml", "notes.txt", ".hidden/x.yaml", "a/.y.yaml"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text("")
    assert [p.relative_to(tmp_path).as_posix() for p in folder_specs(tmp_path)] == ["a/c.yaml", "a/z.yml", "b.yaml"]
    with expand_specs([tmp_path / "b.yaml", tmp_path / "a"], "graspcli validate") as args:
        assert [Path(p).relative_to(tmp_path).as_posix() for p in args.paths] == ["b.yaml", "a/c.yaml", "a/z.yml"]
        assert args.problems == ()


def test_validate_a_folder(monkeypatch):
    monkeypatch.chdir(ROOT)
    r = runner.invoke(app, ["validate", "specs/kinematics"])
    assert r.exit_code == 0, r.output
    expected = sorted(p.as_posix() for p in Path("specs/kinematics").glob("*.yaml"))
    assert [line.split(": ")[0] for line in r.stderr.splitlines() if line.endswith(": ok")] == expected


def test_a_folder_without_specs_is_an_input_problem_and_the_rest_still_runs(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    r = runner.invoke(app, ["validate", str(empty), str(SPECS / "cube-four-point.yaml")])
    assert r.exit_code == 2
    assert f"{empty}: a folder without *.yaml or *.yml files" in r.stderr
    assert f"{SPECS / 'cube-four-point.yaml'}: ok" in r.stderr


def test_a_spec_on_stdin(tmp_path):
    text = (SPECS / "planar-disk-three-point.yaml").read_text()
    r = runner.invoke(app, ["validate", "-"], input=text)
    assert r.exit_code == 0 and "-: ok" in r.stderr, r.output
    bad = "object: {shape: {sphere: 0.05}}\ncontacts: [{position: [0, 0, 0.05], normal: [0, 0, 0]}]\n"
    r = runner.invoke(app, ["validate", "-"], input=bad)
    assert r.exit_code == 2
    assert "-: contacts[0].normal: expected a non-zero 3-vector, got [0, 0, 0]" in r.stderr
    assert "stdin.yaml" not in r.stderr  # the temporary copy is not the user's business


def test_the_report_of_a_spec_on_stdin_names_it_dash(tmp_path):
    text = (SPECS / "planar-disk-three-point.yaml").read_text().replace("name: planar-disk-three-point\n", "")
    r = runner.invoke(app, ["optimize", "-", "-o", str(tmp_path), "-q"], input=text)
    assert r.exit_code == 0, r.output
    report = load_report(tmp_path / "stdin.report.json")
    assert report["spec"] == "-" and report["name"] == "stdin"


def test_every_table_of_a_spec_on_stdin_names_it_dash_and_two_runs_agree(tmp_path):
    # the temporary copy's path (a new one in every run) was in summary.csv, the run's tables and NAME.report.csv
    text = (SPECS / "mls-soft-box.yaml").read_text()
    runs = []
    for k in range(2):
        out = tmp_path / f"o{k}"
        r = runner.invoke(app, ["analyze", "-", "-o", str(out), "-q", "--format", "both"], input=text)
        assert r.exit_code == 0, r.output
        tables = sorted(p.name for p in out.glob("*.csv"))
        assert {"summary.csv", "contacts.csv", "mls-soft-box.report.csv"} <= set(tables)
        texts = {name: (out / name).read_text(encoding="utf-8") for name in tables}
        for name, body in texts.items():
            assert "stdin.yaml" not in body, name
            assert body.splitlines()[1].startswith("-,"), name  # the spec column: "-"
        assert load_report(out / "mls-soft-box.report.json")["spec"] == "-"
        runs.append(texts)
    assert runs[0] == runs[1]


def test_a_relative_file_path_in_a_spec_on_stdin_says_to_give_absolute_paths():
    text = "object: {mesh: ../meshes/mug.ply}\ncontacts: [{position: [0, 0, 0.05], normal: [0, 0, -1]}]\n"
    r = runner.invoke(app, ["validate", "-"], input=text)
    assert r.exit_code == 2
    assert ("-: object.mesh: mesh file not found: ../meshes/mug.ply "
            "(a spec on stdin names its files by absolute paths)") in r.stderr, r.stderr
    assert "graspcli-stdin-" not in r.stderr  # the private folder is not the user's business either


def test_stdin_is_one_spec():
    r = runner.invoke(app, ["validate", "-", "-"], input="object: {shape: {sphere: 0.05}}\n")
    assert r.exit_code == 2 and "'-' was given more than once" in r.stderr


def test_kinematics_takes_format_and_seed(tmp_path, monkeypatch, shipped_outputs):
    monkeypatch.chdir(ROOT)
    spec = "specs/kinematics/sphere-on-plane.yaml"
    a, b = tmp_path / "a", shipped_outputs("kinematics")  # b: the session's run without the options
    r = runner.invoke(app, ["kinematics", spec, "-o", str(a), "-q", "--format", "both", "--seed", "3"])
    assert r.exit_code == 0, r.output
    assert (a / "sphere-on-plane.report.csv").is_file() and (a / "sphere-on-plane.report.json").is_file()
    assert (a / "sphere-on-plane.report.json").read_bytes() == (b / "sphere-on-plane.report.json").read_bytes()


def test_optimize_takes_format(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    r = runner.invoke(app, ["optimize", "specs/quadruped-stand.yaml", "-o", str(tmp_path), "-q", "--format", "csv"])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "quadruped-stand.report.csv").is_file()
    assert not (tmp_path / "quadruped-stand.report.json").exists()


def test_render_out_draws_into_another_folder(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.chdir(ROOT)
    a, b = tmp_path / "a", tmp_path / "b"
    r = runner.invoke(app, ["analyze", "specs/planar-four-cable.yaml", "-o", str(a), "-q"])
    assert r.exit_code == 0, r.output
    before = sorted(p.name for p in a.iterdir())
    r = runner.invoke(app, ["render", str(a), "-o", str(b), "-q"])
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in a.iterdir()) == before  # the source folder is left as it was
    drawn = {p.name for p in b.iterdir()}
    assert {"planar-four-cable.report.json", "planar-four-cable.workspace.csv", "index.html"} <= drawn
    assert any(n.endswith(".png") for n in drawn)
    assert (b / "planar-four-cable.report.json").read_bytes() == (a / "planar-four-cable.report.json").read_bytes()
    r = runner.invoke(app, ["render", str(tmp_path / "missing"), "-o", str(b), "-q"])
    assert r.exit_code == 2 and "no such file or folder" in r.stderr


def test_a_folder_gives_each_command_the_specs_it_runs():
    every = folder_specs(SPECS)
    kin = [p for p in every if p.parent.name == "kinematics"]
    with expand_specs([SPECS], "graspcli kinematics", "kinematics") as args:
        assert [Path(p) for p in args.paths] == kin
        assert args.notes == (f"graspcli kinematics: {SPECS}: {len(every) - len(kin)} specs of another command left out "
                              "(kinematics specs run with 'graspcli kinematics', the others with 'graspcli analyze' "
                              "or 'optimize')",)
    with expand_specs([SPECS], "graspcli analyze", "analyze") as args:
        assert [Path(p) for p in args.paths] == [p for p in every if p not in kin]
    with expand_specs([SPECS], "graspcli validate") as args:  # validate checks every spec
        assert [Path(p) for p in args.paths] == every and args.notes == ()
    named = SPECS / "kinematics" / "sphere-on-plane.yaml"
    with expand_specs([named], "graspcli analyze", "analyze") as args:  # a file named is run (and refused) as given
        assert args.paths == (str(named),)


@pytest.mark.parametrize("seed, bound", [("-1", "greater than or equal to 0"),
                                         (str(2**63), "less than or equal to 9223372036854775807")])
def test_a_seed_the_spec_would_refuse_is_a_usage_error_before_any_work(tmp_path, seed, bound):
    # -1 used to fail each sampled spec while it ran; 2**63 ran and wrote a seed no spec may hold
    out = tmp_path / "out"
    r = runner.invoke(app, ["analyze", str(SPECS / "cube-four-point.yaml"), "-o", str(out), f"--seed={seed}"])
    assert r.exit_code == 2 and "--seed" in r.output and bound in r.output, r.output
    assert not out.exists()
    ok = runner.invoke(app, ["analyze", str(SPECS / "cube-four-point.yaml"), "-o", str(out), "-q", f"--seed={2**63 - 1}"])
    assert ok.exit_code == 0, ok.output


def test_an_empty_out_is_a_usage_error_not_the_current_folder(tmp_path, monkeypatch):
    # Path("") is "."; -o "$OUT" with OUT unset wrote the reports into the current folder
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["analyze", str(SPECS / "cube-four-point.yaml"), "-o", ""])
    assert r.exit_code == 2 and "an empty path" in r.output, r.output
    assert list(tmp_path.iterdir()) == []
    r = runner.invoke(app, ["analyze", str(SPECS / "cube-four-point.yaml"), "-o", ".", "-q"])
    assert r.exit_code == 0 and (tmp_path / "cube-four-point.report.json").is_file(), r.output


@pytest.mark.parametrize("args", [["analyze", ""], ["optimize", "", "-o", "out"], ["validate", ""],
                                  ["render", ""], ["render", "specs", "-o", ""], ["merge", "", "-o", "out"]])
def test_an_empty_path_argument_is_refused(tmp_path, monkeypatch, args):
    # Path("") is "."; "$SPEC" with SPEC unset ran every spec under the current folder, recursively (and render
    # drew, or copied reports, into it)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "specs").mkdir()
    (tmp_path / "specs" / "a.yaml").write_text((SPECS / "cube-four-point.yaml").read_text())
    r = runner.invoke(app, args)
    assert r.exit_code == 2 and "an empty path" in r.output, r.output
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["a.yaml", "specs"]


def test_validate_refuses_a_report_name_given_twice_as_a_run_does(tmp_path):
    # validate said "2 ok" of a batch that analyze then refused
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    a.write_text((SPECS / "cube-four-point.yaml").read_text())
    b.write_text(a.read_text())
    for command in (["validate"], ["analyze", "-o", str(tmp_path / "out")]):
        r = runner.invoke(app, [*command, str(a), str(b)])
        assert r.exit_code == 2 and "1 ok, 1 invalid" in r.output, r.output
        assert f"{b}: name: report name 'cube-four-point' is already used by {a} in this run" in r.output, r.output


def test_the_same_file_given_twice_says_so(tmp_path):
    one = SPECS / "cube-four-point.yaml"
    r = runner.invoke(app, ["analyze", str(one), str(SPECS / ".." / "specs" / one.name), "-o", str(tmp_path / "o")])
    assert r.exit_code == 2 and "1 ok, 1 invalid" in r.output, r.output
    assert "is already used by" in r.output and "(the same file, given twice)" in r.output, r.output


def test_a_newline_in_a_file_name_keeps_each_stderr_line_one_line(tmp_path):
    folder = tmp_path / "specs"
    folder.mkdir()
    (folder / "a\nb.yaml").write_text((SPECS / "cube-four-point.yaml").read_text().replace("name: cube-four-point\n", ""))
    (folder / "c\td.yaml").write_text((SPECS / "cube-four-point.yaml").read_text().replace("mu: 0.3", "mu: -1"))
    r = runner.invoke(app, ["analyze", str(folder), "-o", str(tmp_path / "o")])
    assert r.exit_code == 2, r.output
    lines = r.stderr.splitlines()
    # a stem with a line break cannot name a report (it would name the output files): the spec must give name:
    assert any(ln.endswith("a\\nb.yaml: name: the file name cannot be a report name: expected a name without control "
                           "characters (line breaks, tabs...), got 'a\\nb'; give 'name:' in the spec") for ln in lines), lines
    assert any(ln.endswith("c\\td.yaml: defaults.mu: expected a positive number, got -1") for ln in lines), lines
    assert len(lines) == 3, lines  # the two specs' lines and the summary line
