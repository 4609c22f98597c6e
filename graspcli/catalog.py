"""What a spec may name: metrics, objectives, methods, contact models, shipped hands and shapes.

Each list is read from the registry the code itself uses, so it cannot fall
out of step with what specs accept: quality metrics from
:data:`graspcli.quality.METRICS` (description and units from the first line of
each metric's docstring, where the units stand in brackets, or of the
functions it dispatches to), objectives from
:data:`graspcli.forces.program.OBJECTIVES` and the aliases of
:mod:`graspcli.spec.objectives`, methods from
:data:`graspcli.forces.methods.METHODS` (the first line of each solver
module's docstring, read without importing the compiled kernels), contact
models from :class:`graspcli.contact.models.ContactModel` and its aliases,
shapes from :data:`graspcli.spec.grasp.SHAPES`, and hands from the shipped
``hands/*.yaml`` files (the first sentence of each file's header comment).
The only text kept here is what no registry holds: the units of each
objective's value (:data:`OBJECTIVE_UNITS`, checked against the registry by
the tests).
"""
from __future__ import annotations

import ast
import importlib.util
import re
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Entry:
    """One name a spec may use.

    Attributes
    ----------
    name : str
        What the spec writes.
    description : str
        One line.
    units : str
        The units of its value (``-`` for a pure number), or ``""`` where a value has none.
    """

    name: str
    description: str
    units: str = ""


#: objective → units of ``forces.value`` (Σ fn and max fn are forces; Σ‖x_i‖² squares forces and, for soft
#: contacts, moments; the LMI costs are dimensionless once P is)
OBJECTIVE_UNITS: dict[str, str] = {
    "min_normal_sum": "N",
    "min_max_normal": "N",
    "min_norm": "N² (N²·m² for a soft contact's mn)",
    "closed_form": "N²",
    "analytic_center": "-",
    "barrier": "-",
    "internal_scaling": "-",
}

_UNITS = re.compile(r"\[([^\[\]]+)\]")


def _first_line(doc: str | None) -> str:
    text = (doc or "").strip()
    return " ".join(text.split("\n\n")[0].split())


def _split_units(line: str) -> tuple[str, str]:
    """(the line without its bracketed units, the units) of a docstring's first line."""
    found = list(_UNITS.finditer(line))  # the units are the last bracket ("∈ [0, 1] [-]")
    if not found:
        return line.replace("``", ""), ""
    m = found[-1]
    text = (line[: m.start()].rstrip() + line[m.end():]).strip().replace("``", "")
    return re.sub(r"\s+([.,;:])", r"\1", text), m.group(1)


def _metric_function(name: str):
    """The quality function behind base metric ``name`` (the one whose docstring describes it)."""
    import importlib

    # modules by path: graspcli.quality re-exports some metric functions under their module's name
    mods = [importlib.import_module(f"graspcli.quality.{m}") for m in
            ("wrench_space", "algebraic", "geometric", "task", "robust", "min_friction", "friction_margin")]
    stem = re.sub(r"_(l1|linf)$", "", name)
    for candidate in (name, stem, f"{stem}_scale", f"{stem}_margin"):
        for mod in mods:
            f = getattr(mod, candidate, None)
            if callable(f) and f.__doc__:
                return f
    return None


def _callee_units(f) -> str:
    """The units of the functions of ``f``'s module that ``f`` calls, when they all agree (a dispatcher's)."""
    import inspect
    import sys
    import textwrap

    module = sys.modules[f.__module__]
    tree = ast.parse(textwrap.dedent(inspect.getsource(f)))
    called = {n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}
    found = {_split_units(_first_line(getattr(module, c).__doc__))[1] for c in sorted(called)
             if callable(getattr(module, c, None)) and getattr(module, c).__doc__}
    found.discard("")
    return found.pop() if len(found) == 1 else ""


def metrics() -> list[Entry]:
    """Every quality metric ``analysis.quality`` takes: the base metrics, their ``robust_`` forms, ``p_force_closure``."""
    from graspcli.quality import BASE_METRICS, HIGHER_IS_BETTER, METRICS

    out = []
    for name in METRICS:
        base = name[len("robust_"):] if name.startswith("robust_") else name
        f = _metric_function(base)
        text, units = _split_units(_first_line(f.__doc__ if f else ""))
        units = units or (_callee_units(f) if f else "")
        text = text.rstrip(".")
        norm = {"l1": "L1", "linf": "L∞"}.get(base.rsplit("_", 1)[-1])
        if norm and norm not in text:
            text = f"{text} ({norm} norm)"
        if base in BASE_METRICS and base != name:
            text = f"mean over perturbed grasps of {base}"
        if "better" not in text:
            text += "; higher is better" if HIGHER_IS_BETTER[name] else "; lower is better"
        out.append(Entry(name, text, units))
    return out


def objectives() -> list[Entry]:
    """Every ``forces.objective``, with its cost, its aliases and the units of its value."""
    from graspcli.forces.program import CABLE_ONLY_OBJECTIVES, OBJECTIVES
    from graspcli.spec.objectives import aliases_of

    out = []
    for name, cost in OBJECTIVES.items():
        extra = [f"aliases: {', '.join(aliases_of(name))}"] if aliases_of(name) else []
        if name in CABLE_ONLY_OBJECTIVES:
            extra.append("cable robots only")
        tail = f" ({'; '.join(extra)})" if extra else ""
        out.append(Entry(name, f"minimise {cost}{tail}", OBJECTIVE_UNITS[name]))
    return out


def _module_doc(module: str) -> str:
    """The first line of a module's docstring, read from its source (a numba kernel is not imported)."""
    spec = importlib.util.find_spec(module)
    if spec is None or spec.origin is None:
        return ""
    return _first_line(ast.get_docstring(ast.parse(Path(spec.origin).read_text(encoding="utf-8"))))


def methods() -> list[Entry]:
    """Every ``forces.method``, what it is and which objectives it solves."""
    from graspcli.forces.methods import METHODS

    out = []
    for m in METHODS.values():
        module = m.kernel or m.solve.__module__
        text = re.sub(rf"^``{m.name}``:\s*", "", _module_doc(module)).rstrip(".")
        out.append(Entry(m.name, f"{text}; solves {', '.join(m.objectives)}", ""))
    return out


def models() -> list[Entry]:
    """Every contact ``model``, its force coordinates x_i and the names of the literature it accepts."""
    from graspcli.contact.models import MODEL_ALIASES, ContactModel

    # a patch's coordinates are its four corners' point-contact ones (contact.models)
    coords = {1: "[fn]", 3: "[ft1, ft2, fn]", 4: "[ft1, ft2, fn, mn]", 12: "four corners' [ft1, ft2, fn]"}
    out = []
    for m in ContactModel:
        aliases = [a for a, c in MODEL_ALIASES.items() if c == m.value]
        tail = f" (also: {', '.join(aliases)})" if aliases else ""
        units = "N, N·m (mn)" if m.has_torsion else "N"
        out.append(Entry(m.value, f"x_i = {coords[m.dim()]}{tail}", units))
    return out


def shapes() -> list[Entry]:
    """Every primitive ``object.shape`` and the sizes it takes [m]."""
    from graspcli.spec.grasp import SHAPES

    out = []
    for name, (planar_only, spatial_only, takes) in SHAPES.items():
        where = " (planar specs)" if planar_only else " (spatial specs)" if spatial_only else ""
        out.append(Entry(name, f"{takes}{where}", "m"))
    return out


def hands_folder() -> Path:
    """The shipped hand files' folder (``hands/`` beside the package)."""
    return Path(__file__).resolve().parent.parent / "hands"


def _header(path: Path) -> str:
    """The first sentence of a YAML file's leading comment."""
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        lines.append(line.lstrip("#").strip())
    text = " ".join(lines)
    m = re.search(r"[.:](\s|$)", text)
    return text[: m.start()] if m else text


def hands() -> list[Entry]:
    """Every shipped hand file (``hand:`` in a spec names it by its path)."""
    folder = hands_folder()
    files = sorted(folder.glob("*.yaml")) if folder.is_dir() else []
    return [Entry(f"hands/{f.name}", _header(f), "") for f in files]


#: catalog name → its lister, in the order ``graspcli list`` shows them
CATALOGS = {
    "metrics": metrics,
    "objectives": objectives,
    "methods": methods,
    "models": models,
    "hands": hands,
    "shapes": shapes,
}
