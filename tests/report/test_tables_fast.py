"""The run tables' CSV fast paths give the text of the plain ones: cells by position, columns dropped without parsing."""
from __future__ import annotations

import csv
import io
import random

import pytest

from graspcli.report import tables as T
from graspcli.report.csvfmt import cell

# no carriage return: the writer (lineterminator "\n") leaves it unquoted and the reader splits the row there, so
# such a text has no reading back; no cell holds one (names refuse control characters, messages are one line)
CELLS = ["", "0.0", "1.5", "-2e-05", "true", "point", "a,b", 'say "hi"', "two\nlines", "ü", " ", ",", '"', "x" * 40]
VALUES = [None, 0.0, -0.0, 1.25, 3e-300, 12345678901234.0, 7, True, False, "soft", "a,b", 'q"q', "l\nl", [1.0, 2.0]]


def _plain_text(rows, cols, header):
    """The writer before the fast path: every column of every row through cell()."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    if header:
        w.writerow(cols)
    for r in rows:
        w.writerow([cell(r.get(c)) for c in cols])
    return buf.getvalue()


def _plain_kept(body, cols, kept):
    """Dropping columns by reading the rows back and writing the kept cells."""
    idx = [cols.index(c) for c in kept]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    for line in csv.reader(io.StringIO(body, newline="")):
        w.writerow([line[i] for i in idx])
    return buf.getvalue()


def test_cells_by_position_are_the_plain_text():
    rng = random.Random(7)
    for _ in range(3000):
        cols = tuple(f"c{i}" for i in range(rng.randint(1, 12)))
        rows = []
        for _ in range(rng.randint(0, 4)):
            keys = rng.sample(cols + ("extra", "other"), rng.randint(0, len(cols) + 2))
            rows.append({k: rng.choice(VALUES) for k in keys})
        header = rng.random() < 0.5
        assert T._csv_text(rows, cols, header) == _plain_text(rows, cols, header)


def test_kept_columns_are_the_plain_rewrite():
    rng = random.Random(11)
    plain_only = rng.random() < 0.5
    for _ in range(4000):
        cols = tuple(f"c{i}" for i in range(rng.randint(1, 10)))
        pool = CELLS[:6] if plain_only else CELLS  # many bodies without a quote: the split path
        plain_only = rng.random() < 0.5
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        for _ in range(rng.randint(0, 5)):
            w.writerow([rng.choice(pool) for _ in cols])
        body = buf.getvalue()
        kept = tuple(c for c in cols if rng.random() < 0.6) or cols[:1]
        assert T._kept_columns(body, cols, kept) == _plain_kept(body, cols, kept)


@pytest.mark.parametrize("body", ["", ",\n", "a,b\n,\n", "x,,y\n", 'p,"q,r"\n', 'p,"q\nr"\n,\n'])
def test_edge_bodies(body):
    cols = ("a", "b", "c") if body.startswith("x") else ("a", "b")
    for kept in ({cols[0]}, set(cols), {cols[-1]}, set(cols[:2])):
        k = tuple(c for c in cols if c in kept)
        assert T._kept_columns(body, cols, k) == _plain_kept(body, cols, k)
