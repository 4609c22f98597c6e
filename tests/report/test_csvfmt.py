"""Summary CSV cells: booleans, floats to 12 significant digits, empty for None."""
from __future__ import annotations

from graspcli.report import write_csv


def test_csv_cells():
    text = write_csv([{"spec": "a.yaml", "force_closure": True, "value": 1 / 3, "message": None}], ("spec", "force_closure", "value", "message"))
    assert text.splitlines() == ["spec,force_closure,value,message", f"a.yaml,true,{float(f'{1/3:.12g}')},"]
