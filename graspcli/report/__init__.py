"""Reports out: strict, sorted, fixed-precision JSON; CSV; atomic writes."""
from graspcli.report.atomic import write_atomic
from graspcli.report.csvfmt import columns, summary_rows, write_csv
from graspcli.report.jsonfmt import canonical, dumps_json

__all__ = ["write_atomic", "dumps_json", "canonical", "summary_rows", "write_csv", "columns"]
