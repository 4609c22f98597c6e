"""``model: patch`` and ``forces.friction_margin`` in specs: what is accepted and what each mistake gets."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from graspcli.contact.models import ContactModel
from graspcli.errors import SpecError
from graspcli.spec import load_spec

SPECS = Path(__file__).resolve().parents[2] / "specs"


def _write(tmp_path: Path, raw: dict, name: str = "s") -> Path:
    out = tmp_path / f"{name}.yaml"
    out.write_text(yaml.safe_dump(raw))
    return out


def _pad_spec(**contact) -> dict:
    raw = yaml.safe_load((SPECS / "patch-pad-box.yaml").read_text())
    raw["contacts"][0].update(contact)
    return raw


def test_shipped_patch_spec_builds_patch_contacts_with_their_edge():
    spec = load_spec(SPECS / "patch-pad-box.yaml")
    c = spec.contacts[0]
    assert c.model is ContactModel.PATCH and c.size == (0.02, 0.01)
    assert np.allclose(c.frame[:, 0], [0, 0, 1]) and np.allclose(c.frame[:, 2], [0, 1, 0])


@pytest.mark.parametrize("change, where, words", [
    ({"size": None}, "contacts[0].size", "required for model 'patch'"),
    ({"size": [0.02]}, "contacts[0].size", "two edge lengths"),
    ({"size": [0.02, -0.01]}, "contacts[0].size", "two edge lengths"),
    ({"edge": [0, 2, 0]}, "contacts[0].edge", "parallel"),
    ({"mu_torsion": 0.01}, "contacts[0].mu_torsion", "no mu_torsion"),
    ({"model": "point"}, "contacts[0].size", "only a 'patch'"),
])
def test_patch_mistakes_are_located(tmp_path, change, where, words):
    raw = _pad_spec(**change)
    if raw["contacts"][0].get("size") is None:
        raw["contacts"][0].pop("size")
    with pytest.raises(SpecError) as exc:
        load_spec(_write(tmp_path, raw))
    assert any(p.field == where and words in p.message for p in exc.value.problems), exc.value.problems


def test_sampled_contacts_cannot_be_patches(tmp_path):
    raw = yaml.safe_load((SPECS / "sampling" / "box-antipodal.yaml").read_text())
    raw["object"].pop("mesh", None)
    raw["defaults"] = dict(raw.get("defaults") or {}, model="patch")
    with pytest.raises(SpecError) as exc:
        load_spec(_write(tmp_path, raw))
    assert any(p.field == "defaults.model" and "patch" in p.message for p in exc.value.problems)


def test_patch_feet_refuse_leg_jacobians(tmp_path):
    raw = yaml.safe_load((SPECS / "legged-biped-patch.yaml").read_text())
    raw["feet"][1]["jacobian"] = [[1, 0], [0, 1], [0, 0]]
    with pytest.raises(SpecError) as exc:
        load_spec(_write(tmp_path, raw))
    assert any(p.field == "feet[1].jacobian" for p in exc.value.problems)


def test_friction_margin_reaches_the_records():
    assert load_spec(SPECS / "box-friction-margin.yaml").forces.friction_margin == 0.8
    assert load_spec(SPECS / "quadruped-friction-margin.yaml").forces.friction_margin == 0.7
    assert load_spec(SPECS / "quadruped-stand.yaml").forces.friction_margin is None
