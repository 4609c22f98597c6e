"""Contacts whose normal was seen before take the kept unit normal and frame: the same bits, never a shared buffer."""
from __future__ import annotations

import numpy as np
import pytest

from graspcli.contact import models
from graspcli.contact.frames import contact_frame, unit
from graspcli.contact.models import Contact, ContactModel


def _normals(rng: np.random.Generator) -> list[np.ndarray]:
    axes = [s * np.eye(3)[i] for i in range(3) for s in (1.0, -1.0)]
    signed_zeros = [np.array([-0.0, 0.0, 1.0]), np.array([0.0, -0.0, -1.0]), np.array([-0.0, -0.0, -2.0])]
    random = list(rng.normal(size=(1500, 3))) + list(np.round(rng.normal(size=(500, 3)), 1))
    drawn = axes + signed_zeros + random
    return [drawn[i] for i in rng.integers(0, len(drawn), size=6000)]  # many repeats, in random order


def _record(c: Contact) -> tuple:
    return (c.position.tobytes(), c.normal.tobytes(), c.frame.tobytes(), c.model, c.mu, c.mu_torsion, c.planar)


def test_kept_frames_give_the_records_computed_afresh(monkeypatch):
    rng = np.random.default_rng(4)
    normals = _normals(rng)
    models._FRAMES.clear()
    kept = [Contact(np.zeros(3), n.copy(), ContactModel.POINT) for n in normals]
    assert models._FRAMES  # normals were kept, and later contacts used them
    for c, n in zip(kept, normals):
        u = unit(n)
        assert c.normal.tobytes() == u.tobytes(), n
        assert c.frame.tobytes() == contact_frame(u).tobytes(), n
    monkeypatch.setattr(models, "_FRAMES_KEPT", 0)
    models._FRAMES.clear()
    afresh = [Contact(np.zeros(3), n.copy(), ContactModel.POINT) for n in normals]
    assert not models._FRAMES
    assert [_record(c) for c in kept] == [_record(c) for c in afresh]


def test_records_never_share_the_kept_arrays():
    models._FRAMES.clear()
    a = Contact(np.zeros(3), np.array([0.0, 0.0, 1.0]))
    b = Contact(np.ones(3), np.array([0.0, 0.0, 1.0]))
    kept_n, kept_frame = models._FRAMES[np.array([0.0, 0.0, 1.0]).tobytes()]
    for c in (a, b):
        assert not np.shares_memory(c.normal, kept_n) and not np.shares_memory(c.frame, kept_frame)
        assert not c.normal.flags.writeable and not c.frame.flags.writeable
    assert not np.shares_memory(a.frame, b.frame)


@pytest.mark.parametrize("bad", [[0.0, 0.0, 0.0], [np.nan, 0.0, 1.0], [np.inf, 0.0, 0.0]])
def test_a_refused_normal_is_refused_every_time(bad):
    models._FRAMES.clear()
    for _ in range(2):
        with pytest.raises(ValueError, match="expected a non-zero vector"):
            Contact(np.zeros(3), np.array(bad))
    assert not models._FRAMES
