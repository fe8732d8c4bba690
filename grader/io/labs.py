"""labs/<id>/lab.toml -> LabSpec, validated with precise messages.

Format (docs/labs.md has the full reference):

    id = "lighting-terms"            # must equal the folder name
    title = "..."
    kind = "lighting"                # or "colour"
    files = ["phong.vert", "phong.frag"]
    provides_nmatrix = true          # lighting labs: is Nmatrix bound for the student?
    mutants = ["diffuse-not-clamped", ...]   # catalogue ids diagnosed in this lab
    alpha_points = 0                 # lighting labs: points for writing material.diffuse.a
                                     # (0: the alpha is judged as a finding, worth nothing)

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
import math
import re
from dataclasses import fields, replace
from functools import lru_cache
from pathlib import Path

from ..model.errors import LabError
from ..model.lab import RENDERER_NAMES, LabSpec, ProgramSpec, Tolerance
from ..model.request import GradingOptions, GradingRequest
from . import toml_cache
from .lab_kinds import KINDS, interface_kinds, kinds_phrase
from .locations import builtin_root, course_root, labs_dirs, reference_dirs, scenes_dirs

_LAB_KEYS = {"id", "title", "kind", "files", "provides_nmatrix", "mutants", "alpha_points", "programs", "tolerance", "checks",
             "description", "interface", "feedback", "renderer"}
_FEEDBACK_KEYS = {"language", "repairs"}
_LANGUAGE = re.compile(r"[a-z]{2,3}(?:[_-][A-Za-z]{2})?")
_PROGRAM_KEYS = {"name", "vertex", "fragment", "reference"}
_CHECK_KEYS = {"id", "title", "points", "hidden", "mutants", "tolerance", "description"}
# each kind of lab has its own kind of check, with its keys besides these (io/lab_kinds.py)
_TOL_KEYS = {f.name for f in fields(Tolerance)}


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
        changes[key] = _finite(src, table, key, where)
    return replace(base, **changes)


def _finite(src: str, table: dict, key: str, where: str) -> float:
    """A number >= 0 that is neither nan nor inf (TOML has both literals)."""
    v = float(_get(src, table, key, (int, float), where))
    if not math.isfinite(v):
        raise LabError(src, where + key, f"must be a finite number, got {v!r}")
    if v < 0:
        raise LabError(src, where + key, "must be >= 0")
    return v


def _hint(word: str, known) -> str:
    close = difflib.get_close_matches(word, sorted(known), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def scene_file(name: str) -> Path | None:
    """The file a check's ``scene`` names, by io.scenes.scene_path's rule, without loading any mesh code.

    In each scenes/ folder (the course's, then the built-in one): ``<name>.toml`` at
    the top, else the one such file in a subfolder (not lib/); None when there is none
    or several.
    """
    given = Path(name)
    rel = given if given.suffix == ".toml" else given.with_name(given.name + ".toml")
    for root in scenes_dirs():
        if rel.parts and rel.parts[0] != "lib" and (root / rel).is_file():
            return root / rel
        found = [p for p in root.rglob(rel.name) if p.relative_to(root).parts[0] != "lib"]
        if found:
            return found[0] if len(found) == 1 else None
    return None


@lru_cache(maxsize=8)
def _catalogue_ids(path: Path, table: str, mtime: float) -> frozenset[str]:
    # A catalogue that cannot be read is the lab's fault, said here, when the lab is loaded:
    # a worker reads the catalogue only when a diagnosis needs it, so it would otherwise be
    # found at the first failing submission, with the passing ones graded before it.
    try:
        data = toml_cache.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise LabError(str(path), "-", f"cannot be read: {exc}") from None
    except toml_cache.TOMLSyntaxError as exc:
        raise LabError(str(path), "-", f"not valid TOML: {exc}") from None
    return frozenset(m.get("id") for m in data.get(table, []) if isinstance(m, dict))


def known_mutants(kind: str) -> frozenset[str]:
    """The mistake ids a lab of ``kind`` may list: its kind's catalogue's (none for a kind without one)."""
    rel = KINDS[kind].catalogue
    ids: frozenset[str] = frozenset()
    if rel is None:
        return ids
    for folder in reference_dirs():  # a course's catalogue adds to the built-in one
        path = folder / rel
        try:
            mtime = path.stat().st_mtime
        except OSError:
            continue
        ids |= _catalogue_ids(path, "mutant", mtime)
    return ids


class LabProblems(LabError):
    """Every missing scene, reference shader and unknown mistake id of one lab file, said together.

    A lab's shape (types, keys) stops at its first error, but what it names can
    be looked up all at once, so a teacher (and ``glgrade validate``) sees every
    broken name in one go. ``problems`` holds one LabError each; the message is
    their lines.
    """

    def __init__(self, problems: list[LabError]):
        first = problems[0]
        super().__init__(first.source, first.key, first.why)
        self.problems = tuple(problems)
        self.args = ("\n".join(str(p) for p in problems),)

    def __str__(self) -> str:
        return self.args[0]


def _check_mutants(src: str, key: str, ids, kind: str, allow_star: bool, problems: list[LabError]) -> None:
    known = known_mutants(kind)
    for i, m in enumerate(ids):
        if m == "*" and allow_star:
            continue
        if KINDS[kind].catalogue is None:
            problems.append(LabError(src, f"{key}[{i}]", f"{m!r}: a {kind} lab has no catalogue of mistakes"))
        elif m not in known:
            problems.append(LabError(src, f"{key}[{i}]",
                                     f"{m!r} is not in the catalogue of {kind} mistakes{_hint(m, known)}"))


def _key_order(key: str) -> tuple:
    """Problems in the file's order: the lab's mutants and programs first, then check by check."""
    m = re.match(r"(\w+)(?:\[(\d+)\])?", key)
    section = {"mutants": 0, "programs": 1, "checks": 2}.get(m.group(1), 3) if m else 3
    return (section, int(m.group(2)) if m and m.group(2) else -1, key)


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
        data = toml_cache.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise LabError(src, "-", "file not found") from None
    except toml_cache.TOMLSyntaxError as exc:
        raise LabError(src, "-", f"not valid TOML: {exc}") from None
    _unknown(src, "", data, _LAB_KEYS)
    lab_id = _get(src, data, "id", str)
    if lab_id != path.parent.name:
        raise LabError(src, "id", f"{lab_id!r} must equal the lab's folder name {path.parent.name!r}")
    kind = _get(src, data, "kind", str, default="lighting")
    if kind not in KINDS:
        raise LabError(src, "kind", f"must be {kinds_phrase()}, got {kind!r}")
    lab_kind = KINDS[kind]
    files = _str_list(src, data, "files", "")
    if not files:
        raise LabError(src, "files", "a lab names at least one file the student submits")

    problems: list[LabError] = []  # names that do not resolve: collected, raised together at the end
    programs = []
    for i, p in enumerate(_get(src, data, "programs", list, default=[])):
        where = f"programs[{i}]."
        _unknown(src, where, p, _PROGRAM_KEYS)
        spec = ProgramSpec(*(_get(src, p, k, str, where) for k in ("name", "vertex", "fragment", "reference")))
        for k in ("vertex", "fragment"):
            if getattr(spec, k) not in files:
                raise LabError(src, where + k, f"{getattr(spec, k)!r} is not one of the lab's files {list(files)}")
        missing = [f"{spec.reference}{ext}" for ext in (".vert", ".frag")
                   if not any((d / f"{spec.reference}{ext}").is_file() for d in reference_dirs())]
        if missing:
            known = {p.stem for d in reference_dirs() for p in d.glob("*.frag")}
            problems.append(LabError(src, where + "reference", f"no reference shader {' or '.join(missing)} in "
                                                               f"reference_shaders/{_hint(spec.reference, known)}"))
        programs.append(spec)
    if lab_kind.programs and not programs:
        raise LabError(src, "programs", f"a {kind} lab needs at least one program")
    names = {p.name for p in programs}

    lab_tol = _tolerance(src, _get(src, data, "tolerance", dict, default={}), "tolerance.", Tolerance())
    checks, seen = [], set()
    for i, c in enumerate(_get(src, data, "checks", list)):
        where = f"checks[{i}]."
        _unknown(src, where, c, _CHECK_KEYS | lab_kind.check_keys)
        cid = _get(src, c, "id", str, where)
        if cid in seen:
            raise LabError(src, where + "id", f"duplicate check id {cid!r}")
        seen.add(cid)
        points = _finite(src, c, "points", where)
        common = dict(
            id=cid,
            title=_get(src, c, "title", str, where, default=cid),
            points=points,
            hidden=_get(src, c, "hidden", bool, where, default=False),
            mutants=_str_list(src, c, "mutants", where),
            tolerance=_tolerance(src, _get(src, c, "tolerance", dict, where, default={}), where + "tolerance.", lab_tol),
            description=_get(src, c, "description", str, where, default=""),
        )
        _check_mutants(src, where + "mutants", common["mutants"], kind, allow_star=True, problems=problems)
        table = _CheckTable(src, where, c, frozenset(names), "tolerance" in data or "tolerance" in c, problems)
        checks.append(lab_kind.build_check(table, common))
    if not checks:
        raise LabError(src, "checks", "a lab needs at least one check (it is empty)")
    lab_mutants = _str_list(src, data, "mutants", "")
    _check_mutants(src, "mutants", lab_mutants, kind, allow_star=False, problems=problems)
    if problems:
        raise LabProblems(sorted(problems, key=lambda e: _key_order(e.key)))

    interface = solution = None
    if "interface" in data:
        if not lab_kind.interface:
            raise LabError(src, "interface", f"only {interface_kinds()} labs have an interface profile")
        from .profiles import lab_profile

        table = data["interface"]
        if isinstance(table, dict) and "solution" in table:
            table = dict(table)
            solution = _solution_folder(src, path.parent, table.pop("solution"), files)
        interface = lab_profile(table, src, path.parent, [(p.name, p.vertex, p.fragment) for p in programs])

    feedback = _get(src, data, "feedback", dict, default={})
    _unknown(src, "feedback.", feedback, _FEEDBACK_KEYS)
    language = _get(src, feedback, "language", str, "feedback.", default=None)
    if language is not None and not _LANGUAGE.fullmatch(language):
        raise LabError(src, "feedback.language", f"{language!r} is not a language code (e.g. 'cs', 'en', 'pt_BR')")

    return LabSpec(
        id=lab_id,
        title=_get(src, data, "title", str, default=lab_id),
        kind=kind,
        root=path.parent,
        files=files,
        programs=tuple(programs),
        provides_nmatrix=_get(src, data, "provides_nmatrix", bool, default=True),
        checks=tuple(checks),
        mutants=lab_mutants,
        alpha_points=_alpha_points(src, data),
        description=_get(src, data, "description", str, default=""),
        interface=interface,
        interface_solution=solution,
        repairs=_feedback(src, data),
        feedback_language=language,
        renderer=_renderer(src, data),
    )


def _solution_folder(src: str, root: Path, value, files) -> str:
    """``[interface] solution``: a folder inside the lab that holds every file the lab grades."""
    if not isinstance(value, str) or not value:
        raise LabError(src, "interface.solution", f"must be a folder of the lab, got {value!r}")
    folder = (root / value).resolve()
    if not folder.is_dir() or root.resolve() not in folder.parents:
        raise LabError(src, "interface.solution", f"{value!r} is not a folder inside the lab")
    missing = [f for f in files if not (folder / f).is_file()]
    if missing:
        raise LabError(src, "interface.solution", f"{value}/ lacks {', '.join(missing)}, which the lab grades")
    return value


def _renderer(src: str, data: dict) -> str | None:
    """``renderer``: the lab's own choice of renderer (below --renderer and GLGRADE_RENDERER)."""
    name = _get(src, data, "renderer", str, default=None)
    if name is not None and name not in RENDERER_NAMES:
        raise LabError(src, "renderer", f"must be one of {', '.join(map(repr, RENDERER_NAMES))}, got {name!r}")
    return name


REPAIR_MODES = ("line", "edit", "off")


def _feedback(src: str, data: dict) -> str:
    """``[feedback] repairs``: how much of a verified repair the students see."""
    table = _get(src, data, "feedback", dict, default={})
    mode = _get(src, table, "repairs", str, "feedback.", default="line")
    if mode not in REPAIR_MODES:
        raise LabError(src, "feedback.repairs", f"must be one of {', '.join(map(repr, REPAIR_MODES))}, got {mode!r}")
    return mode


class _CheckTable:
    """One [[checks]] table for its kind's build_check (io/lab_kinds.py CheckTable)."""

    def __init__(self, src: str, where: str, table: dict, program_names: frozenset[str], tolerance_written: bool,
                 problems: list[LabError]):
        self.src, self.where, self.table = src, where, table
        self.program_names, self.tolerance_written, self._problems = program_names, tolerance_written, problems

    def get(self, key, typ, default=...):
        return _get(self.src, self.table, key, typ, self.where, default=default)

    def str_list(self, key):
        return _str_list(self.src, self.table, key, self.where)

    def error(self, key, why) -> LabError:
        return LabError(self.src, self.where + key, why)

    def problem(self, key, why) -> None:
        self._problems.append(LabError(self.src, self.where + key, why))

    def scene_exists(self, name) -> bool:
        return scene_file(name) is not None

    def scene_hint(self, name) -> str:
        return _hint(name, {p.stem for d in scenes_dirs() for p in d.rglob("*.toml")})


def _alpha_points(src: str, data: dict) -> float:
    points = float(_get(src, data, "alpha_points", (int, float), default=0))
    if not points >= 0.0 or points == float("inf"):
        raise LabError(src, "alpha_points", f"must be a finite number >= 0, got {points!r}")
    return points


def _lab_files() -> dict[str, Path]:
    """lab id -> lab.toml, the course's labs before (and instead of) built-in ones of the same id."""
    found: dict[str, Path] = {}
    for folder in labs_dirs():
        for p in sorted(folder.glob("*/lab.toml")):
            found.setdefault(p.parent.name, p)
    return dict(sorted(found.items()))


def lab_origins() -> dict[str, str]:
    """lab id -> "course" or "built-in", only when a course is in use (else empty)."""
    course = course_root()
    if course is None or course == builtin_root():  # GLGRADE_ROOT naming the built-in data itself
        return {}
    return {lab_id: "course" if path.is_relative_to(course) else "built-in" for lab_id, path in _lab_files().items()}


def list_labs() -> list[LabSpec]:
    return [load_lab(p) for p in _lab_files().values()]


def resolve_request(lab_id: str, options: GradingOptions) -> GradingRequest:
    """The request grading the lab ``lab_id`` (an id or a folder) with ``options``: the lab and the
    interface profile asked for (``options.interface``) loaded here, once, for every step after."""
    return GradingRequest.of(find_lab(lab_id, options.interface), options)


def find_lab(lab_id: str, interface: str | None = None) -> LabSpec:
    """A lab by id (folder under a labs/ folder, the course's first) or by path to its folder;
    with ``interface`` (``--interface NAME|FILE``), graded through that profile instead of its own."""
    if interface:
        from .profiles import with_interface

        return with_interface(find_lab(lab_id), interface)
    candidate = Path(lab_id)
    if (candidate / "lab.toml").is_file():
        return load_lab(candidate)
    labs = _lab_files()
    if lab_id not in labs:
        known = sorted(labs)
        close = difflib.get_close_matches(lab_id, known, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise LabError(None, lab_id, f"no such lab (known: {', '.join(known) or 'none'}){hint}")
    return load_lab(labs[lab_id])
