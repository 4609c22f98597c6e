"""Snapshots of whole reports of the shipped specs.

Floats are compared after rounding to 9 significant digits, and magnitudes
below 1e-9 (solver noise such as residuals of 1e-16) are taken as 0, so the
snapshots pin every key and every number that means something, not the last
bits of floating point. Update with ``pytest --snapshot-update`` after an
intended change, and review the diff.
"""
from __future__ import annotations

import pytest

from conftest import SPECS, load_report, normalise

SHIPPED = sorted(p.name for p in SPECS.glob("*.yaml"))




@pytest.fixture(scope="module")
def out(shipped_outputs):
    return shipped_outputs("analyze")


@pytest.mark.parametrize("name", SHIPPED)
def test_report_snapshot(out, name, snapshot):
    rep = load_report(out / name.replace(".yaml", ".report.json"))
    assert normalise(rep) == snapshot
