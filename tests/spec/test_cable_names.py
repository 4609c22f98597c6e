"""A cable spec names each cable and each workspace obstacle once (the report lists them by name)."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from graspcli.errors import SpecError
from graspcli.spec import load_spec

ROOT = Path(__file__).resolve().parents[2]
PLANAR = yaml.safe_load((ROOT / "specs" / "planar-four-cable.yaml").read_text())


def _spec(tmp_path: Path, obstacles=None, cables=None, platform_shape=False) -> Path:
    doc = yaml.safe_load(yaml.safe_dump(PLANAR))
    if obstacles is not None:
        doc["workspace"].update(criteria=["interference_free"], obstacles=obstacles)
    if platform_shape:
        doc["platform"]["shape"] = {"rectangle": [0.2, 0.1]}
    if cables is not None:
        for cable, name in zip(doc["cables"], cables):
            if name is None:
                del cable["name"]
            else:
                cable["name"] = name
    p = tmp_path / "c.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


def _lines(path: Path) -> list[str]:
    with pytest.raises(SpecError) as err:
        load_spec(path)
    return [f"{q.field}: {q.message}" for q in err.value.problems]


def _disk(name=None, x=0.5):
    return {**({"name": name} if name is not None else {}), "shape": {"disk": 0.05}, "pose": {"position": [x, -0.6]}}


def test_an_obstacle_name_given_twice_is_refused_where_it_repeats(tmp_path):
    p = _spec(tmp_path, obstacles=[_disk("post", 0.5), _disk("crate", -0.5), _disk("post", 0.0)])
    assert _lines(p) == ["workspace.obstacles[2].name: name 'post' is already used by workspace.obstacles[0]"]


def test_an_obstacle_name_may_not_be_another_obstacles_default_name(tmp_path):
    p = _spec(tmp_path, obstacles=[_disk(None, 0.5), _disk("obstacle0", -0.5)])
    assert _lines(p) == ["workspace.obstacles[1].name: name 'obstacle0' is already used by workspace.obstacles[0]"]


WHY = " (the interference column names cables, obstacles and the platform's shape alike)"


def test_an_obstacle_may_not_take_a_cables_name(tmp_path):
    # the interference column would read 'upper-left/lower-left' for either pair
    p = _spec(tmp_path, obstacles=[_disk("post", 0.5), _disk("lower-left", -0.5), _disk("lower-left", 0.0)])
    assert _lines(p) == ["workspace.obstacles[2].name: name 'lower-left' is already used by workspace.obstacles[1]",
                         f"workspace.obstacles[1].name: name 'lower-left' is already used by cables[3]{WHY}"]


def test_with_a_platform_shape_no_obstacle_or_cable_is_named_platform(tmp_path):
    p = _spec(tmp_path, obstacles=[_disk("platform", 0.5)], cables=["platform", "b", "c", "d"], platform_shape=True)
    assert _lines(p) == [f"cables[0].name: name 'platform' is already used by platform.shape{WHY}",
                         f"workspace.obstacles[0].name: name 'platform' is already used by platform.shape{WHY}"]
    # without a shape the platform is no body of the scan: either may take the name
    assert load_spec(_spec(tmp_path, obstacles=[_disk("platform", 0.5)])).criteria.obstacles[0].name == "platform"
    assert load_spec(_spec(tmp_path, obstacles=[_disk("post", 0.5)], cables=["platform", "b", "c", "d"])).names[0] == "platform"


def test_distinct_obstacle_names_and_default_names_are_kept(tmp_path):
    spec = load_spec(_spec(tmp_path, obstacles=[_disk("post", 0.5), _disk(None, -0.5), _disk(None, 0.0)]))
    assert [o.name for o in spec.criteria.obstacles] == ["post", "obstacle1", "obstacle2"]


def test_a_cable_name_given_twice_is_refused_where_it_repeats(tmp_path):
    p = _spec(tmp_path, cables=["upper-left", "upper-right", "upper-left", None])
    assert _lines(p) == ["cables[2].name: name 'upper-left' is already used by cables[0]"]
    p = _spec(tmp_path, cables=[None, "cable0", "a", "b"])
    assert _lines(p) == ["cables[1].name: name 'cable0' is already used by cables[0]"]
