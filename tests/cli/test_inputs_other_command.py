"""A folder that holds only specs another command runs is an input error, as a folder without YAML is."""
from __future__ import annotations

import shutil

from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.cli.inputs import expand_specs

from conftest import SPECS

runner = CliRunner()


def test_a_folder_of_another_commands_specs_is_a_problem_naming_that_command(tmp_path):
    kin = SPECS / "kinematics"
    with expand_specs([kin], "graspcli analyze", "analyze") as args:
        assert args.paths == () and args.notes == ()
        (line,) = args.problems
        assert line.startswith(f"{kin}: a folder holding only specs of another command")
        assert "'graspcli kinematics'" in line and "'graspcli analyze'" in line
    grasps = tmp_path / "grasps"
    grasps.mkdir()
    shutil.copy(SPECS / "mls-soft-box.yaml", grasps)
    with expand_specs([grasps], "graspcli kinematics", "kinematics") as args:
        (line,) = args.problems
        assert "1 spec," in line and "'graspcli analyze' or 'graspcli optimize'" in line
    with expand_specs([grasps, kin], "graspcli validate") as args:  # validate checks every spec: no problem
        assert args.problems == () and len(args.paths) > 1


def test_the_command_exits_2_with_one_line_even_quiet(tmp_path):
    # it used to print nothing, exit 0 and write nothing, so an earlier summary.csv in -o looked current
    out = tmp_path / "out"
    r = runner.invoke(app, ["analyze", str(SPECS / "kinematics"), "-o", str(out), "-q"])
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "only specs of another command" in lines[0] and "'graspcli kinematics'" in lines[0]
    r = runner.invoke(app, ["analyze", str(SPECS / "kinematics"), str(SPECS / "mls-soft-box.yaml"), "-o", str(out), "-q"])
    assert r.exit_code == 2 and (out / "mls-soft-box.report.json").is_file()  # the spec given still runs
