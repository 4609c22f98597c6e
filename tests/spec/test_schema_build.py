"""The spec models' validators are built on first use, once, whatever the threads (graspcli.spec.schema.built)."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

_PROBE = """
import sys, threading
from graspcli.spec.grasp import GraspModel, RobustModel
from graspcli.spec import load_spec
before = (GraspModel.__pydantic_complete__, RobustModel.__pydantic_complete__)
barrier = threading.Barrier(6)
out = []
def load():
    barrier.wait()
    s = load_spec(sys.argv[1])
    out.append((s.name, s.robust, tuple(tuple(c.position.tolist() + c.frame.ravel().tolist()) for c in s.contacts)))
threads = [threading.Thread(target=load) for _ in range(6)]
for t in threads: t.start()
for t in threads: t.join()
print(before, (GraspModel.__pydantic_complete__, RobustModel.__pydantic_complete__), len(out), len(set(out)))
"""


def test_a_model_is_built_on_its_first_use_and_concurrent_first_uses_agree():
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, "-c", _PROBE, str(ROOT / "specs" / "cube-four-point.yaml")], env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split("\n")[0] == "(False, False) (True, True) 6 1"


def test_a_default_section_and_a_validation_build_their_model():  # and nothing else does
    from pydantic import BaseModel

    from graspcli.spec.schema import Strict, built

    class Section(Strict):
        n: int = 1

    assert not Section.__pydantic_complete__
    assert built(Section)().n == 1 and Section.__pydantic_complete__

    class Other(Strict):
        n: int = 1

    assert Other.model_validate({"n": 2}).n == 2 and built(Other) is Other
    assert issubclass(Other, BaseModel)



def test_validating_a_spec_builds_its_top_model_not_each_section():
    """A section is validated by the top model's validator (it would be one by one, each section building its
    own validator, if the section models validated through an ``__init__`` of their own)."""
    code = ("import sys; from graspcli.spec import load_spec; from graspcli.spec import grasp as g; "
            "load_spec(sys.argv[1]); print(g.GraspModel.__pydantic_complete__, g.ContactModelSpec.__pydantic_complete__, "
            "g.ObjectModel.__pydantic_complete__)")
    r = subprocess.run([sys.executable, "-c", code, str(ROOT / "specs" / "cube-four-point.yaml")],
                       env={**os.environ, "PYTHONPATH": str(ROOT)}, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["True", "False", "False"]
