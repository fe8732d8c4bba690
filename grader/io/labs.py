"""labs/<id>/lab.toml -> LabSpec, validated with precise messages.

Format (docs/labs.md has the full reference):

    id = "lighting-terms"            # must equal the folder name
    title = "..."
    kind = "lighting"                # or "colour"
    files = ["phong.vert", "phong.frag"]
    provides_nmatrix = true          # lighting labs: is Nmatrix bound for the student?
    mutants = ["diffuse-not-clamped", ...]   # catalogue ids diagnosed in this lab

    [[programs]]                     # lighting labs
    name = "phong"; vertex = "phong.vert"; fragment = "phong.frag"; reference = "phong"

    [interface]                      # optional: what the students write to (docs/interface.md)
    profile = "learnopengl"          # a built-in name or a profile file; or an inline profile table
    declared_in = "starter"          # optional: shaders that declare the whole interface (checked)

    [tolerance]                      # optional lab-wide override of Tolerance fields

    [[checks]]
    id = "diffuse"; title = "..."; points = 2
    program = "phong"; scene = "sphere-directional"; term = "diffuse"
    # colour labs: function = "rgb_to_hls"
    hidden = false; vary = ["lights"]; mutants = [...]; description = "..."
    [checks.tolerance]               # optional per-check override
"""
from __future__ import annotations

import difflib
import tomllib
from dataclasses import fields, replace
from pathlib import Path

from ..model.errors import LabError
from ..model.lab import TERMS, CheckSpec, LabSpec, ProgramSpec, Tolerance
from .locations import labs_dir

_LAB_KEYS = {"id", "title", "kind", "files", "provides_nmatrix", "mutants", "programs", "tolerance", "checks", "description",
             "interface"}
_PROGRAM_KEYS = {"name", "vertex", "fragment", "reference"}
_CHECK_KEYS = {"id", "title", "points", "program", "scene", "term", "function", "hidden", "vary", "mutants", "tolerance", "description"}
_TOL_KEYS = {f.name for f in fields(Tolerance)}
_VARY = {"lights", "material"}


def _unknown(src: str, where: str, table: dict, allowed: set[str]) -> None:
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(key, sorted(allowed), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise LabError(src, f"{where}{key}", f"unknown key{hint}")


def _get(src: str, table: dict, key: str, typ, where: str = "", default=...):
    if key not in table:
        if default is ...:
            raise LabError(src, where + key, "is required")
        return default
    value = table[key]
    ok = isinstance(value, typ) and not (typ in (int, float, (int, float)) and isinstance(value, bool))
    if not ok:
        name = getattr(typ, "__name__", None) or "/".join(t.__name__ for t in typ)
        raise LabError(src, where + key, f"must be {name}, got {value!r}")
    return value


def _tolerance(src: str, table: dict, where: str, base: Tolerance) -> Tolerance:
    _unknown(src, where, table, _TOL_KEYS)
    changes = {}
    for key, value in table.items():
        v = _get(src, table, key, (int, float), where)
        if v < 0:
            raise LabError(src, where + key, "must be >= 0")
        changes[key] = float(v)
    return replace(base, **changes)


def _str_list(src, table, key, where) -> tuple[str, ...]:
    items = _get(src, table, key, list, where, default=[])
    for i, x in enumerate(items):
        if not isinstance(x, str):
            raise LabError(src, f"{where}{key}[{i}]", f"must be a string, got {x!r}")
    return tuple(items)


def load_lab(path: str | Path) -> LabSpec:
    """Load ``labs/<id>/lab.toml`` (or the folder holding it)."""
    path = Path(path)
    if path.is_dir():
        path = path / "lab.toml"
    src = str(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise LabError(src, "-", "file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise LabError(src, "-", f"not valid TOML: {exc}") from None
    _unknown(src, "", data, _LAB_KEYS)
    lab_id = _get(src, data, "id", str)
    if lab_id != path.parent.name:
        raise LabError(src, "id", f"{lab_id!r} must equal the lab's folder name {path.parent.name!r}")
    kind = _get(src, data, "kind", str, default="lighting")
    if kind not in ("lighting", "colour"):
        raise LabError(src, "kind", f"must be 'lighting' or 'colour', got {kind!r}")
    files = _str_list(src, data, "files", "")
    if not files:
        raise LabError(src, "files", "a lab names at least one file the student submits")

    programs = []
    for i, p in enumerate(_get(src, data, "programs", list, default=[])):
        where = f"programs[{i}]."
        _unknown(src, where, p, _PROGRAM_KEYS)
        spec = ProgramSpec(*(_get(src, p, k, str, where) for k in ("name", "vertex", "fragment", "reference")))
        for k in ("vertex", "fragment"):
            if getattr(spec, k) not in files:
                raise LabError(src, where + k, f"{getattr(spec, k)!r} is not one of the lab's files {list(files)}")
        programs.append(spec)
    if kind == "lighting" and not programs:
        raise LabError(src, "programs", "a lighting lab needs at least one program")
    names = {p.name for p in programs}

    lab_tol = _tolerance(src, _get(src, data, "tolerance", dict, default={}), "tolerance.", Tolerance())
    checks, seen = [], set()
    for i, c in enumerate(_get(src, data, "checks", list)):
        where = f"checks[{i}]."
        _unknown(src, where, c, _CHECK_KEYS)
        cid = _get(src, c, "id", str, where)
        if cid in seen:
            raise LabError(src, where + "id", f"duplicate check id {cid!r}")
        seen.add(cid)
        points = float(_get(src, c, "points", (int, float), where))
        if points < 0:
            raise LabError(src, where + "points", "must be >= 0")
        check = CheckSpec(
            id=cid,
            title=_get(src, c, "title", str, where, default=cid),
            points=points,
            program=_get(src, c, "program", str, where, default=None),
            scene=_get(src, c, "scene", str, where, default=None),
            term=_get(src, c, "term", str, where, default="full"),
            function=_get(src, c, "function", str, where, default=None),
            hidden=_get(src, c, "hidden", bool, where, default=False),
            vary=_str_list(src, c, "vary", where),
            mutants=_str_list(src, c, "mutants", where),
            tolerance=_tolerance(src, _get(src, c, "tolerance", dict, where, default={}), where + "tolerance.", lab_tol),
            description=_get(src, c, "description", str, where, default=""),
        )
        if kind == "lighting":
            if check.program not in names:
                raise LabError(src, where + "program", f"must name one of the lab's programs {sorted(names)}")
            if not check.scene:
                raise LabError(src, where + "scene", "is required for a lighting check")
            if check.term not in TERMS:
                raise LabError(src, where + "term", f"must be one of {', '.join(TERMS)}")
        elif not check.function:
            raise LabError(src, where + "function", "is required for a colour check")
        for v in check.vary:
            if v not in _VARY:
                raise LabError(src, where + "vary", f"{v!r} is not one of {sorted(_VARY)}")
        if check.vary and not check.hidden:
            raise LabError(src, where + "vary", "only hidden checks vary their scene")
        checks.append(check)

    interface = None
    if "interface" in data:
        if kind != "lighting":
            raise LabError(src, "interface", "only lighting labs have an interface profile")
        from .profiles import lab_profile

        interface = lab_profile(data["interface"], src, path.parent, [(p.vertex, p.fragment) for p in programs])

    return LabSpec(
        id=lab_id,
        title=_get(src, data, "title", str, default=lab_id),
        kind=kind,
        root=path.parent,
        files=files,
        programs=tuple(programs),
        provides_nmatrix=_get(src, data, "provides_nmatrix", bool, default=True),
        checks=tuple(checks),
        mutants=_str_list(src, data, "mutants", ""),
        description=_get(src, data, "description", str, default=""),
        interface=interface,
    )


def list_labs() -> list[LabSpec]:
    return [load_lab(p) for p in sorted(labs_dir().glob("*/lab.toml"))]


def find_lab(lab_id: str) -> LabSpec:
    """A lab by id (folder under labs/) or by path to its folder."""
    candidate = Path(lab_id)
    if (candidate / "lab.toml").is_file():
        return load_lab(candidate)
    path = labs_dir() / lab_id / "lab.toml"
    if not path.is_file():
        known = sorted(p.parent.name for p in labs_dir().glob("*/lab.toml"))
        close = difflib.get_close_matches(lab_id, known, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise LabError(None, lab_id, f"no such lab (known: {', '.join(known) or 'none'}){hint}")
    return load_lab(path)
