"""The ``forces`` keys of surface contacts and of a friction safety factor.

:func:`surface_forces` gives the keys a force solution adds to the report's
``forces`` block when the spec uses them, and none otherwise (so reports of
specs without patches or a margin are unchanged):

- ``friction_margin``: the safety factor s the forces were solved with (on
  cones of friction s·μ; ``friction_use`` is against the full μ, so ≤ s);
- ``patches``: one entry per patch contact, in contact order, from its corner
  forces (:mod:`graspcli.contact.patch`), every use measured against the
  patch's full μ.
"""
from __future__ import annotations

import numpy as np

from graspcli.contact.cones import friction_use
from graspcli.contact.patch import caron_cwc, cop_use, net_friction_use, patch_wrench, yaw_limits
from graspcli.forces.solution import ForceSolution
from graspcli.tol import UNLOADED_RTOL, chop
from graspcli.wrench.system import WrenchSystem


def patch_entries(system: WrenchSystem, x: np.ndarray) -> list[dict]:
    """Per patch of ``system``: net force, CoP, yaw moment, corner forces and how close each is to its limit.

    ``x`` (m,) are the contact coordinates of ``system.contacts`` (the corners'
    [ft1, ft2, fn] in the patch frame). Forces [N], lengths [m], moments [N·m].
    """
    out = []
    blocks = system.blocks(x)
    # a corner whose fn is rounding next to the largest load uses nothing (the rule of forces_block)
    unloaded = UNLOADED_RTOL * max(float(np.max(x[system.normal_indices], initial=0.0)), 1e-300)
    for src, first in system.patches:
        patch = system.sources[src]
        corners = np.array([blocks[first + j] for j in range(4)])
        pw = patch_wrench(patch.size, corners)
        fmax = float(np.max(np.abs(corners), initial=0.0))
        entry: dict = {
            "contact": src,
            "position": patch.position.tolist(),
            "normal": patch.normal.tolist(),
            "mu": patch.mu,
            "corners": [first + j for j in range(4)],
            "size": list(patch.size),
            "frame": patch.frame.tolist(),
            "force": chop(pw.force, fmax).tolist(),
            "moment": chop(pw.moment, fmax).tolist(),
            "cop": None if pw.cop is None else chop(pw.cop, max(patch.size)).tolist(),
            "yaw_moment": float(chop(np.array([pw.yaw_moment]), fmax)[0]),
            "corner_forces": chop(corners, fmax).tolist(),
            "corner_friction_use": [friction_use(c, xi, unloaded) for c, xi in
                                    zip(system.contacts[first : first + 4], corners)],
            "friction_use": net_friction_use(patch.mu, pw.force),
            "cop_use": cop_use(patch.size, pw.cop),
        }
        if patch.name is not None:
            entry["name"] = patch.name
        if pw.cop is not None:
            half = 0.5 * np.asarray(patch.size)
            entry["cop_margin"] = float(np.min(half - np.abs(pw.cop)))
            lim = yaw_limits(patch.size, patch.mu, pw.force, pw.moment)
            if lim is not None:
                # the limits of τz about the centre, moved to the normal through the CoP like the yaw moment
                shift = float(pw.moment[2] - pw.yaw_moment)
                lo, hi = lim[0] - shift, lim[1] - shift
                entry["yaw_limits"] = [lo, hi]
                entry["yaw_margin"] = float(min(pw.yaw_moment - lo, hi - pw.yaw_moment))
        # Caron et al.'s closed-form conditions (corner pyramids, which contain the exact cones): all ≥ 0
        entry["cwc_slacks"] = caron_cwc(patch.size, patch.mu, pw.wrench)
        out.append(entry)
    return out


def surface_forces(system: WrenchSystem, sol: ForceSolution, friction_margin: float | None = None) -> dict:
    """The ``forces`` keys of patches and of a friction margin for ``sol`` on ``system`` (the full-μ system).

    Empty when ``system`` has no patch and no margin was given.
    """
    out: dict = {}
    if friction_margin is not None:
        out["friction_margin"] = float(friction_margin)
    if system.patches:
        out["patches"] = patch_entries(system, chop(sol.x)) if sol.ok and sol.x is not None else []
    return out
