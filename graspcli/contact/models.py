"""Contact models (MLS §5.2) and the contact record.

Force coordinates ``x_i`` per model (contract §1):

================  =========================  ==========================================
model             x_i                        friction set FC_i
================  =========================  ==========================================
frictionless      [fn]                       fn ≥ 0
point             [ft1, ft2, fn]             ‖ft‖ ≤ μ fn
soft              [ft1, ft2, fn, mn]         sqrt(‖ft‖²/μ² + mn²/μt²) ≤ fn  (elliptic)
soft-linear       [ft1, ft2, fn, mn]         ‖ft‖/μ + |mn|/μt ≤ fn         (linear)
patch             four corners' [ft1, ft2, fn]  ‖ft_j‖ ≤ μ fn_j at each corner j
================  =========================  ==========================================

Planar grasps (p = 3) use ``[fn]`` and ``[ft, fn]``; torsion has no planar meaning.

A ``patch`` is a rectangular surface contact (a foot sole, a flat finger pad)
of full edge lengths ``size = (a, b)`` along its frame's t1 and t2. Its exact
contact wrench cone is what point contacts with friction at its four corners
can apply (Caron, Pham & Nakamura 2015), so a wrench system never holds a
patch: it holds the patch's corner contacts (:mod:`graspcli.contact.patch`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from enum import Enum

import numpy as np

from graspcli.contact.frames import contact_frame, planar_contact_frame, unit
from graspcli.tol import FRAME_TOL
from graspcli.typed import ArrayLike, FloatArray, frozen


class ContactModel(str, Enum):
    """The contact models of MLS Table 5.2 (plus the linearised soft finger)."""

    FRICTIONLESS = "frictionless"
    POINT = "point"
    SOFT = "soft"
    SOFT_LINEAR = "soft-linear"
    PATCH = "patch"

    @property
    def has_friction(self) -> bool:
        """Whether the contact transmits tangential force (every model but frictionless)."""
        return self is not ContactModel.FRICTIONLESS

    @property
    def has_torsion(self) -> bool:
        """Whether x_i carries a moment mn about the normal (the soft models)."""
        return self in (ContactModel.SOFT, ContactModel.SOFT_LINEAR)

    @property
    def has_lmi_block(self) -> bool:
        """Whether FC_i is {x_i : P_i(x_i) ⪰ 0} for an MLS §5.2 block of size ≤ 2.

        False for ``soft-linear``, whose cone is polyhedral in (‖ft‖, mn). A
        ``patch`` is solved as its corner point contacts, which have such blocks.
        """
        return self is not ContactModel.SOFT_LINEAR

    @property
    def is_surface(self) -> bool:
        """Whether the contact is a surface patch, solved as its corner point contacts."""
        return self is ContactModel.PATCH

    def dim(self, planar: bool = False) -> int:
        """Number of force coordinates m_i (a patch: its four corners' three each)."""
        if self is ContactModel.PATCH:
            return 12
        if planar:
            return 1 if self is ContactModel.FRICTIONLESS else 2
        return {"frictionless": 1, "point": 3, "soft": 4, "soft-linear": 4}[self.value]

    def normal_index(self, planar: bool = False) -> int:
        """Index of fn within x_i.

        Raises
        ------
        ValueError
            For a ``patch``, whose four corners each have their own fn.
        """
        if self is ContactModel.PATCH:
            raise ValueError("a patch has one normal force per corner; expand it into its corner contacts")
        if self is ContactModel.FRICTIONLESS:
            return 0
        return 1 if planar else 2


#: The literature's names of the contact models (MLS Table 5.2; Salisbury's
#: "hard finger" and "soft finger"; the PCWF / SFC / FPC abbreviations of
#: Mason & Salisbury), each to the canonical model name reports use.
MODEL_ALIASES: dict[str, str] = {
    "hard finger": "point",
    "hard point": "point",
    "point contact with friction": "point",
    "PCWF": "point",
    "soft finger": "soft",
    "soft finger contact": "soft",
    "SFC": "soft",
    "linear soft finger": "soft-linear",
    "frictionless point": "frictionless",
    "frictionless point contact": "frictionless",
    "point contact without friction": "frictionless",
    "FPC": "frictionless",
    "surface contact": "patch",
    "rectangular patch": "patch",
}


#: the given normal's bytes → (its unit normal, the tangent rule's frame of it), both read-only: a spec's
#: normals repeat (a box's six face normals, the same finger normal in many grasps), and the two are a
#: pure function of the normal's bits (its bytes, so that -0.0 and 0.0 stay apart)
_FRAMES: dict[bytes, tuple[FloatArray, FloatArray]] = {}
_FRAMES_KEPT = 4096


def _unit_normal(normal: FloatArray) -> tuple[FloatArray, FloatArray | None]:
    """(``unit(normal)``, its kept tangent frame) when this normal was seen before, else (``unit(normal)``, None)."""
    kept = _FRAMES.get(normal.tobytes()) if normal.shape == (3,) else None
    return kept if kept is not None else (unit(normal), None)


def _tangent_frame(normal: FloatArray, n: FloatArray) -> FloatArray:
    """``contact_frame(n)`` of ``n = unit(normal)``, kept with ``n`` for the next contact with this normal."""
    frame = contact_frame(n)
    if len(_FRAMES) < _FRAMES_KEPT:
        _FRAMES[normal.tobytes()] = (frozen(n), frozen(frame))
    return frame


def _positive(x: float) -> bool:
    """Whether ``x`` is finite and positive (``np.isfinite``'s answer, without a ufunc call for a float)."""
    return (math.isfinite(x) if type(x) is float else bool(np.isfinite(x))) and x > 0


@dataclass(frozen=True)
class Contact:
    """One contact on a body, in the body (object) frame.

    Parameters
    ----------
    position : (3,) or (2,) float
        Contact point [m].
    normal : (3,) or (2,) float
        Normal pointing into the body that receives the force; normalised here [-].
    model : ContactModel
    mu : float
        Coulomb friction coefficient [-] (ignored for frictionless).
    mu_torsion : float
        Torsional friction coefficient [m] (soft models only).
    frame : (3, 3) or (2, 2) float, optional
        Contact frame with columns (t1, t2, n) or (t, n); default from the
        contract's tangent rule. Its last column must equal the normal.
    name : str, optional
    size : (2,) float, optional
        A ``patch``'s full edge lengths (a, b) along t1 and t2 [m]; only for patches.
    """

    position: FloatArray
    normal: FloatArray
    model: ContactModel = ContactModel.POINT
    mu: float = 0.5
    mu_torsion: float = 0.0
    frame: FloatArray | None = None
    name: str | None = None
    size: tuple[float, float] | None = None
    planar: bool = field(init=False)

    def __post_init__(self) -> None:
        pos = np.asarray(self.position, dtype=float)
        if pos.shape not in ((2,), (3,)):
            raise ValueError(f"position: expected a 2- or 3-vector, got shape {pos.shape}")
        nrm = np.asarray(self.normal, dtype=float)
        if nrm.shape != pos.shape:
            raise ValueError(f"normal: expected a {pos.size}-vector, got shape {nrm.shape}")
        n, kept_frame = _unit_normal(nrm)
        planar = pos.size == 2
        model = self.model if type(self.model) is ContactModel else ContactModel(self.model)
        if planar and model.has_torsion:
            raise ValueError(f"model {model.value!r} has no planar meaning (torsion is about an in-plane normal)")
        size = None
        if model is ContactModel.PATCH:
            if planar:
                raise ValueError("model 'patch' is a spatial surface contact; planar grasps take point contacts")
            size = tuple(float(v) for v in np.asarray(self.size if self.size is not None else (), dtype=float).ravel())
            if len(size) != 2 or not all(np.isfinite(v) and v > 0 for v in size):
                raise ValueError(f"size: expected two positive edge lengths [a, b] for model 'patch', got {self.size}")
        elif self.size is not None:
            raise ValueError(f"size: only a 'patch' has a size, not model {model.value!r}")
        if model.has_friction and not _positive(self.mu):
            raise ValueError(f"mu: expected a positive number, got {self.mu}")
        if model.has_torsion and not _positive(self.mu_torsion):
            raise ValueError(f"mu_torsion: expected a positive length for model {model.value!r}, got {self.mu_torsion}")
        if self.frame is None:
            if planar:
                frame = planar_contact_frame(n)
            else:
                frame = kept_frame if kept_frame is not None else _tangent_frame(nrm, n)
        else:
            frame = np.asarray(self.frame, dtype=float)
            d = pos.size
            if frame.shape != (d, d):
                raise ValueError(f"frame: expected a ({d}, {d}) rotation, got shape {frame.shape}")
            if not np.allclose(frame.T @ frame, np.eye(d), atol=FRAME_TOL):
                raise ValueError("frame: expected an orthonormal matrix")
            # spatial frames are right-handed; the planar rule t = ẑ × n gives det [t n] = −1
            # (the in-plane part of the spatial frame [ẑ×n, ẑ, n]), so planar frames are not checked for it
            if d == 3 and np.linalg.det(frame) < 0:
                raise ValueError("frame: expected a proper rotation matrix (right-handed)")
            if not np.allclose(frame[:, -1], n, atol=FRAME_TOL):
                raise ValueError("frame: last column must be the unit normal")
        object.__setattr__(self, "position", frozen(pos))
        object.__setattr__(self, "normal", frozen(n))
        object.__setattr__(self, "model", model)
        object.__setattr__(self, "mu", float(self.mu))
        object.__setattr__(self, "mu_torsion", float(self.mu_torsion))
        object.__setattr__(self, "frame", frozen(frame))
        object.__setattr__(self, "planar", planar)
        object.__setattr__(self, "size", size)

    @property
    def dim(self) -> int:
        return self.model.dim(self.planar)

    @property
    def normal_index(self) -> int:
        return self.model.normal_index(self.planar)

    def axis(self) -> FloatArray:
        """The cone axis a_i (m_i,): the unit-normal, frictionless force."""
        a = np.zeros(self.dim)
        a[self.normal_index] = 1.0
        return a

    def force_basis(self) -> FloatArray:
        """Map (d, m_i) from x_i to the contact force in the body frame [N per unit]."""
        R = self.frame
        if self.model is ContactModel.FRICTIONLESS:
            return R[:, -1:].copy()
        d = self.position.size
        out = np.zeros((d, self.dim))
        out[:, :d] = R
        return out

    def with_friction(self, mu: float) -> "Contact":
        """The same contact with Coulomb coefficient ``mu`` [-]; a soft contact keeps its ratio μt/μ [m].

        A frictionless contact has no μ and is returned as it is.
        """
        if not self.model.has_friction:
            return self
        mu = float(mu)
        return replace(self, mu=mu, mu_torsion=self.mu_torsion * (mu / self.mu))

    def friction_scaled(self, factor: float) -> "Contact":
        """The same contact with μ and μt both multiplied by ``factor`` > 0 (a friction safety factor)."""
        if not self.model.has_friction:
            return self
        f = float(factor)
        return replace(self, mu=self.mu * f, mu_torsion=self.mu_torsion * f)

    def moved(self, rotation: ArrayLike, translation: ArrayLike) -> "Contact":
        """The same contact after a rigid motion ``p ↦ R p + t`` of the body."""
        R = np.asarray(rotation, dtype=float)
        return Contact(
            position=R @ self.position + np.asarray(translation, dtype=float),
            normal=R @ self.normal,
            model=self.model,
            mu=self.mu,
            mu_torsion=self.mu_torsion,
            frame=R @ self.frame,
            name=self.name,
            size=self.size,
        )
