"""Parquet out: a run table's CSV text as a typed Parquet file (pyarrow, the ``parquet`` extra).

The Parquet file holds exactly the CSV's cells, typed by the table's data
dictionary (:func:`graspcli.report.tables.data_dictionary`): ``string``,
``int64``, ``float64`` and ``bool`` columns, empty cells as nulls, so pandas
and polars read the same dtypes whatever the values (a column of blanks and
numbers is still float64). Written atomically, like every output.
"""
from __future__ import annotations

import csv
import io
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from graspcli.errors import RunError
from graspcli.report.atomic import write_atomic
from graspcli.report.jsonfmt import canonical


def require_pyarrow() -> None:
    """Check that pyarrow can be imported, before a run starts.

    Raises
    ------
    RunError
        pyarrow is not installed (``--format parquet`` needs the ``parquet`` extra).
    """
    try:
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise RunError('graspcli: --format parquet needs pyarrow: pip install "graspcli[parquet]"') from None


def _typed(value: str, dtype: str) -> Any:
    if value == "":
        return None
    if dtype == "int64":
        return int(value)
    if dtype == "float64":
        return float(value)
    if dtype == "bool":
        return {"true": True, "false": False}[value]
    return value


def parse_csv(text: str, dtypes: Mapping[str, str]) -> tuple[tuple[str, ...], list[dict[str, Any]]]:
    """(columns, rows) of CSV text, each cell typed by ``dtypes[column]`` (``string`` when not listed).

    Raises ValueError (or KeyError for a boolean that is not ``true``/``false``) for a cell of the wrong type.
    """
    reader = csv.reader(io.StringIO(text))
    header = tuple(next(reader, ()))
    rows = [{c: _typed(v, dtypes.get(c, "string")) for c, v in zip(header, line)} for line in reader]
    return header, rows


def _infer(values: list[Any]) -> str:
    """The dtype of a column of Python values (None ignored): bool, int64, float64, else string."""
    kinds = {type(v) for v in values if v is not None}
    if kinds and kinds <= {bool}:
        return "bool"
    if kinds and kinds <= {int}:
        return "int64"
    if kinds and kinds <= {int, float}:
        return "float64"
    return "string"


def table_bytes(columns: tuple[str, ...], rows: tuple[dict, ...]) -> bytes:
    """Parquet bytes of a spec's side table (``NAME.workspace.parquet``, ...), dtypes from its values.

    Values are canonical first (numpy scalars unwrapped, floats rounded as in
    the CSV), so the Parquet file holds the CSV's numbers; a column whose
    values are all booleans (or integers, or numbers) gets that type, any
    other column is a string column.

    Raises RunError when pyarrow is not installed.
    """
    require_pyarrow()
    import pyarrow as pa
    import pyarrow.parquet as pq

    arrow = {"string": pa.string(), "int64": pa.int64(), "float64": pa.float64(), "bool": pa.bool_()}
    data = [{c: canonical(r.get(c)) for c in columns} for r in rows]
    types = {c: _infer([r[c] for r in data]) for c in columns}
    for r in data:
        for c in columns:
            if types[c] == "string" and r[c] is not None and not isinstance(r[c], str):
                r[c] = str(r[c])
            elif types[c] == "float64" and isinstance(r[c], int):
                r[c] = float(r[c])
    schema = pa.schema([(c, arrow[types[c]]) for c in columns])
    table = pa.Table.from_pylist(data, schema=schema) if data else schema.empty_table()
    buf = io.BytesIO()
    pq.write_table(table, buf)
    return buf.getvalue()


def write_parquet(path: Path, text: str, dtypes: Mapping[str, str]) -> None:
    """Write CSV ``text`` as a Parquet file at ``path`` (temporary file + rename), columns typed by ``dtypes``.

    Raises RunError when pyarrow is not installed (:func:`require_pyarrow`).
    """
    require_pyarrow()
    import pyarrow as pa
    import pyarrow.parquet as pq

    arrow = {"string": pa.string(), "int64": pa.int64(), "float64": pa.float64(), "bool": pa.bool_()}
    cols, rows = parse_csv(text, dtypes)
    schema = pa.schema([(c, arrow[dtypes.get(c, "string")]) for c in cols])
    table = pa.Table.from_pylist(rows, schema=schema) if rows else schema.empty_table()
    buf = pa.BufferOutputStream()
    pq.write_table(table, buf)
    write_atomic(path, buf.getvalue().to_pybytes())  # the same temporary-and-rename as every other file
