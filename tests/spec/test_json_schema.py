"""JSON Schemas of specs, hands and reports: generated from the validating models, checked on every shipped file."""
from __future__ import annotations

import json

import pytest
import yaml
from jsonschema import Draft202012Validator
from typer.testing import CliRunner

from graspcli.cli.app import app
from graspcli.errors import SpecError
from graspcli.spec import load_spec
from graspcli.spec.json_schema import SPEC_SYSTEMS, hand_schema, report_schema, spec_schema

from conftest import ROOT, SPECS

runner = CliRunner()
SHIPPED_SPECS = sorted(SPECS.rglob("*.yaml"))
SHIPPED_HANDS = sorted((ROOT / "hands").glob("*.yaml"))


def validator(schema: dict) -> Draft202012Validator:
    Draft202012Validator.check_schema(schema)  # a valid Draft 2020-12 schema, first
    return Draft202012Validator(schema)


@pytest.fixture(scope="module")
def any_spec():
    return validator(spec_schema())


def errors(v: Draft202012Validator, doc) -> list[str]:
    return [f"{'/'.join(map(str, e.absolute_path))}: {e.message}" for e in v.iter_errors(doc)]


@pytest.mark.parametrize("path", SHIPPED_SPECS, ids=lambda p: str(p.relative_to(SPECS)))
def test_every_shipped_spec_validates(path, any_spec):
    doc = yaml.safe_load(path.read_text())
    assert errors(any_spec, doc) == []
    system = doc.get("system", "grasp")
    assert errors(validator(spec_schema(system)), doc) == []


@pytest.mark.parametrize("path", SHIPPED_HANDS, ids=lambda p: p.name)
def test_every_shipped_hand_validates(path):
    assert errors(validator(hand_schema()), yaml.safe_load(path.read_text())) == []


def test_the_schema_refuses_what_the_loader_refuses(any_spec):
    doc = yaml.safe_load((SPECS / "cube-four-point.yaml").read_text())
    assert any("'objct' was unexpected" in e for e in errors(any_spec, {**doc, "objct": 1}))
    bad = json.loads(json.dumps(doc))
    bad["contacts"][0]["normal"] = "up"
    assert errors(any_spec, bad) and errors(validator(spec_schema("grasp")), bad)
    legged = yaml.safe_load((SPECS / "quadruped-stand.yaml").read_text())
    assert any("feet" in e for e in errors(any_spec, {k: v for k, v in legged.items() if k != "feet"}))
    assert errors(any_spec, {**legged, "system": "legs"})  # not a system


def test_a_system_schema_is_that_system_only():
    legged = yaml.safe_load((SPECS / "quadruped-stand.yaml").read_text())
    assert errors(validator(spec_schema("grasp")), legged)
    assert errors(validator(spec_schema("legged")), legged) == []
    with pytest.raises(ValueError, match="expected one of grasp, legged, cable, kinematics"):
        spec_schema("hand")


def test_a_schema_key_is_accepted_by_the_loader_and_the_schema(tmp_path, any_spec):
    text = "$schema: ./graspcli-spec.json\n" + (SPECS / "cube-four-point.yaml").read_text()
    f = tmp_path / "cube.yaml"
    f.write_text(text)
    assert load_spec(f).name == "cube-four-point"
    assert errors(any_spec, yaml.safe_load(text)) == []
    f.write_text("# yaml-language-server: $schema=./graspcli-spec.json\n" + (SPECS / "cube-four-point.yaml").read_text())
    assert load_spec(f).name == "cube-four-point"


def test_the_schema_key_is_not_offered_for_a_misspelt_key(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("zzz: 1\n" + (SPECS / "cube-four-point.yaml").read_text())
    with pytest.raises(SpecError) as exc:
        load_spec(f)
    assert "$schema" not in str(exc.value) and "expected one of analysis" in str(exc.value)


def test_choices_are_enumerated_and_aliased_names_are_not():
    defs = spec_schema("grasp")["$defs"]
    assert defs["SamplingModel"]["properties"]["method"]["enum"] == ["antipodal", "surface"]
    model = defs["DefaultsModel"]["properties"]["model"]["anyOf"][0]
    assert "enum" not in model and "point" in model["examples"] and "hard_finger" in model["description"]


@pytest.fixture(scope="module")
def shipped_reports(shipped_outputs):
    return sorted(p for command in ("analyze", "optimize", "kinematics")
                  for p in shipped_outputs(command).rglob("*.report.json"))


def test_every_shipped_report_validates(shipped_reports):
    v = validator(report_schema())
    systems = set()
    for path in shipped_reports:
        report = json.loads(path.read_text())
        systems.add(report["system"])
        assert errors(v, report) == [], path.name
        assert errors(validator(report_schema(report["system"])), report) == [], path.name
    assert systems == set(SPEC_SYSTEMS)


def test_the_report_schema_pins_the_contract_keys(shipped_reports):
    v = validator(report_schema())
    report = json.loads(next(p for p in shipped_reports if p.name == "cube-four-point.report.json").read_text())
    assert errors(v, {k: x for k, x in report.items() if k != "grasps"})
    broken = json.loads(json.dumps(report))
    broken["grasps"][0]["forces"]["status"] = "done"
    assert errors(v, broken)
    failed = {"format": "graspcli-report/1", "name": "x", "spec": "x.yaml", "system": "grasp", "status": "failed",
              "error": "SolverError: ..."}
    assert errors(v, failed) == []
    assert errors(v, {k: x for k, x in failed.items() if k != "error"})


@pytest.mark.parametrize("args", [["spec"], ["spec", "--system", "cable"], ["hand"], ["report"],
                                  ["report", "--system", "kinematics"]])
def test_graspcli_schema_prints_the_schema(args):
    r = runner.invoke(app, ["schema", *args])
    assert r.exit_code == 0, r.output
    schema = json.loads(r.stdout)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    Draft202012Validator.check_schema(schema)


def test_system_applies_to_specs_and_reports_only():
    r = runner.invoke(app, ["schema", "hand", "--system", "grasp"])
    assert r.exit_code == 2 and "--system applies to spec and report" in r.output


def test_graspcli_schema_columns_prints_the_data_dictionary():
    tables = pytest.importorskip("graspcli.report.tables", reason="the CSV tables' data dictionary is not in this tree")
    r = runner.invoke(app, ["schema", "columns"])
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout) == json.loads(json.dumps(tables.data_dictionary(), ensure_ascii=False))


def test_a_hand_file_takes_a_schema_key(tmp_path):
    from graspcli.spec.hand import load_hand

    f = tmp_path / "jaw.yaml"
    f.write_text("$schema: ./graspcli-hand.json\n" + (ROOT / "hands" / "parallel-jaw.yaml").read_text())
    hand, _ = load_hand(f)
    assert len(hand.fingers) == 2
    assert errors(validator(hand_schema()), yaml.safe_load(f.read_text())) == []
