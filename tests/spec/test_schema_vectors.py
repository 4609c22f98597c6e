"""The vector checks' shortcuts give what the element-by-element check gives, errors included."""
from __future__ import annotations

import math


def test_vectors_of_ints_and_floats_are_what_the_checking_loop_gives():
    import random

    from graspcli.spec import schema

    def by_loop(v, bound):  # the element-by-element check, without the shortcuts
        out = []
        for x in v:
            if isinstance(x, bool) or not isinstance(x, (int, float)):
                fix = schema._text_number_fix(x)
                hint = f" ({schema._fmt(x)} is a string: {fix})" if fix else ""
                raise ValueError(f"expected a vector of numbers, got {schema._fmt(v)}{hint}")
            try:
                f = float(x)
            except OverflowError:
                raise ValueError(f"expected numbers of magnitude at most {bound:g}, got {schema._fmt(v)}") from None
            if not math.isfinite(f):
                raise ValueError(f"expected finite numbers, got {schema._fmt(v)}")
            if abs(f) > bound:
                raise ValueError(f"expected numbers of magnitude at most {bound:g}, got {schema._fmt(v)}")
            out.append(f)
        return tuple(out)

    rng = random.Random(8)
    pool = [0, 1, -1, 7, 10**6, -(10**400), 10**400, 0.5, -0.0, float("inf"), float("nan"), 1e300, True, "1", None]
    for _ in range(5000):
        v = [rng.choice(pool) for _ in range(rng.randint(0, 4))]
        bound = rng.choice((schema.MAX_ABS_NUMBER, 10.0))
        try:
            expected = ("ok", by_loop(v, bound))
        except ValueError as exc:
            expected = ("error", str(exc))
        try:
            got = ("ok", schema._vector(v, bound))
        except ValueError as exc:
            got = ("error", str(exc))
        assert repr(got) == repr(expected), v


def test_the_zero_normal_check_decides_as_the_sum_of_squares_does():
    import random

    from graspcli.spec import schema
    from graspcli.tol import ZERO_NORMAL

    rng = random.Random(9)
    for _ in range(5000):
        scale = ZERO_NORMAL * rng.choice((0.5, 1.0, 1.0 + 1e-15, 2.0, rng.uniform(0.1, 3)))
        v = [rng.uniform(-1, 1) * scale for _ in range(rng.choice((2, 3)))]
        refused = math.sqrt(sum(x * x for x in v)) <= ZERO_NORMAL
        try:
            schema._nonzero_vector(v)
        except ValueError as exc:
            assert refused and ("expected a non-zero" in str(exc) or "expected a direction longer" in str(exc)), v
        else:
            assert not refused, v
