"""``graspcli list``: every name a spec may use, read from the code's own registries."""
from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from graspcli import catalog
from graspcli.cli.app import app
from graspcli.contact.models import ContactModel
from graspcli.forces.methods import METHODS
from graspcli.forces.program import OBJECTIVES
from graspcli.quality import METRICS
from graspcli.spec.grasp import SHAPES

from conftest import ROOT

runner = CliRunner()


def names(what: str) -> list[str]:
    return [e.name for e in catalog.CATALOGS[what]()]


def test_the_lists_are_the_registries():
    assert names("metrics") == list(METRICS)
    assert names("objectives") == list(OBJECTIVES)
    assert names("methods") == list(METHODS)
    assert names("models") == [m.value for m in ContactModel]
    assert names("shapes") == list(SHAPES)
    assert names("hands") == [f"hands/{p.name}" for p in sorted((ROOT / "hands").glob("*.yaml"))]


def test_objective_units_cover_the_objectives_exactly():
    assert set(catalog.OBJECTIVE_UNITS) == set(OBJECTIVES)


@pytest.mark.parametrize("what", sorted(catalog.CATALOGS))
def test_every_entry_has_a_one_line_description(what):
    for e in catalog.CATALOGS[what]():
        assert e.description and "\n" not in e.description, e


def test_every_metric_has_its_units_from_its_docstring():
    by = {e.name: e for e in catalog.metrics()}
    for e in by.values():
        assert e.units, e.name
    assert by["epsilon_l1"].units == "N per N" and by["contact_area"].units == "m²"
    assert by["max_normal_angle"].units == "rad" and by["isotropy"].units == "-"
    assert "higher is better" in by["epsilon_l1"].description and "lower is better" in by["psi"].description
    assert by["robust_min_singular"].description.startswith("mean over perturbed grasps of min_singular")


def test_objectives_name_their_aliases_and_methods_their_objectives():
    by = {e.name: e for e in catalog.objectives()}
    assert "aliases: min_sum" in by["min_normal_sum"].description and by["min_normal_sum"].units == "N"
    assert "cable robots only" in by["closed_form"].description
    methods = {e.name: e for e in catalog.methods()}
    assert methods["newton"].description.endswith("solves analytic_center, barrier")
    assert not methods["newton"].description.startswith("``")


def test_listing_methods_compiles_no_kernel():
    import subprocess
    import sys

    code = ("import sys\nfrom graspcli.catalog import methods\nmethods()\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'numba'))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip().splitlines()[-1] == "[]"


@pytest.mark.parametrize("what", sorted(catalog.CATALOGS))
def test_graspcli_list(what):
    r = runner.invoke(app, ["list", what])
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    assert [line.split()[0] for line in lines] == names(what)
    r = runner.invoke(app, ["list", what, "--json"])
    rows = [json.loads(line) for line in r.stdout.splitlines()]
    assert [row["name"] for row in rows] == names(what)
    assert all(set(row) == {"name", "description", "units"} for row in rows)


def test_an_unknown_list_is_a_usage_error():
    r = runner.invoke(app, ["list", "solvers"])
    assert r.exit_code == 2 and "metrics" in r.output
