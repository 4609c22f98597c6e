"""The API's ``seed=`` takes what ``--seed`` and ``sampling.seed`` take: an int in 0 … 2**63 − 1."""
from __future__ import annotations

import numpy as np
import pytest

import graspcli
from graspcli.errors import SpecError

from conftest import SPECS

SAMPLED = SPECS / "sampling" / "box-antipodal.yaml"
MAX_SEED = 2**63 - 1  # --seed's bound (graspcli/cli/options.py) and sampling.seed's


@pytest.mark.parametrize("command", ["analyze", "optimize"])
@pytest.mark.parametrize("seed", [1.5, 1.0, "1", True, np.bool_(False), b"1", [1]])
def test_a_seed_that_is_not_an_int_is_a_type_error(command, seed):
    # 1.5 and "1" used to run as seed 1
    with pytest.raises(TypeError, match=r"seed: expected a whole number"):
        getattr(graspcli, command)(SAMPLED, seed=seed)


@pytest.mark.parametrize("command", ["analyze", "optimize"])
@pytest.mark.parametrize("seed", [-1, MAX_SEED + 1, 2**64])
def test_a_seed_out_of_bounds_is_a_value_error(command, seed):
    # 2**64 used to run although a spec's sampling.seed refuses it
    with pytest.raises(ValueError, match=rf"seed: expected a whole number in 0 \.\.\. {MAX_SEED}.*got {seed}"):
        getattr(graspcli, command)(SAMPLED, seed=seed)


def test_the_bound_is_the_specs_and_in_bound_seeds_run():
    from graspcli.spec.schema import MAX_SEED as shared

    assert shared == MAX_SEED
    spec = {"object": {"shape": {"box": [0.1, 0.06, 0.04]}},
            "sampling": {"method": "antipodal", "fingers": 2, "candidates": 20, "keep": 1}}
    one = graspcli.analyze(spec, seed=1).to_json()
    assert graspcli.analyze(spec, seed=np.int64(1)).to_json() == one  # numpy integers are ints
    assert graspcli.analyze(spec | {"sampling": spec["sampling"] | {"seed": 1}}).to_json() == one
    assert graspcli.analyze(spec, seed=MAX_SEED).status == "ok"
    with pytest.raises(SpecError, match=f"sampling.seed: expected at most {MAX_SEED}"):
        graspcli.load_spec(spec | {"sampling": spec["sampling"] | {"seed": MAX_SEED + 1}})
