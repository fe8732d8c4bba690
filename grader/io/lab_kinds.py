"""The kinds of lab, registered once: each ``LabKind`` owns what is its own.

A lab's ``kind`` (lab.toml) picks one ``LabKind`` from ``KINDS``, and everything
that differs between kinds asks it instead of testing the kind's name:

- its **check schema**: the keys its checks have besides the common ones, and
  ``build_check``, which reads and validates one ``[[checks]]`` table into the
  kind's CheckSpec (the loader, io/labs.py);
- whether its labs must name ``[[programs]]`` and may have an interface profile;
- its **catalogue** of mistakes: the file, in each reference_shaders/ folder, that
  a lab's ``mutants`` are looked up in (None: the kind has none, and a lab of it may
  list no mistake);
- its **grader**, its **reference submission** writer, its **static problems**
  for ``glgrade validate`` and its **example** lab for ``glgrade init --kind``.  These live on higher floors (grading/, diagnose/,
  colour/) than the loader, so the kind names them by import path
  (``"package.module:name"``), as a plugin's entry point is named, and the floor
  that needs one (the session, validate) imports it then: the loader's floor
  imports nothing above it (tests/test_layers.py checks every path resolves).

A new kind is its own modules plus one ``register`` call; tests/grading/test_lab_kinds.py
adds a toy kind that way.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional, Protocol

from ..model.lab import TERMS, CheckSpec, ColourCheck, LightingCheck


class CheckTable(Protocol):
    """One ``[[checks]]`` table as the loader hands it to a kind's ``build_check``."""

    src: str  # the lab.toml, for messages
    where: str  # "checks[3]."
    table: dict
    program_names: frozenset[str]
    tolerance_written: bool  # the lab or this check wrote a [tolerance] table

    def get(self, key: str, typ, default: Any = ...) -> Any: ...  # typed, "is required" without a default

    def str_list(self, key: str) -> tuple[str, ...]: ...

    def error(self, key: str, why: str) -> Exception: ...  # a LabError to raise: the lab's shape is wrong

    def problem(self, key: str, why: str) -> None: ...  # a name that does not resolve: said with the others

    def scene_exists(self, name: str) -> bool: ...

    def scene_hint(self, name: str) -> str: ...  # " (did you mean 'x'?)" or ""


@dataclass(frozen=True)
class LabKind:
    name: str
    check_keys: frozenset[str]  # a check's keys besides the common ones (io/labs.py _CHECK_KEYS)
    build_check: Callable[[CheckTable, dict], CheckSpec]  # (the table, the common fields) -> the check
    grader: str  # "module:name" of its LabGrader class, made with the GradingSession
    reference_submission: str  # "module:name": write(lab, folder, mutant=None) -> folder, as a student submits
    catalogue: Optional[str] = None  # its mistakes' file under a reference_shaders/ folder
    programs: bool = False  # its labs must name at least one [[programs]]
    interface: bool = False  # its labs are graded through an interface profile
    static_problems: Optional[str] = None  # "module:name": problems(lab) -> ([(key, why)], [warning]), for validate
    example: Optional[str] = None  # "module:name": files(lab_id) -> {path in a course: text}, for glgrade init

    def load(self, attribute: str):
        """The object one of the import paths above names (None for an unset one)."""
        path = getattr(self, attribute)
        if path is None:
            return None
        module, _, name = path.partition(":")
        return getattr(importlib.import_module(module), name)


KINDS: dict[str, LabKind] = {}


def register(kind: LabKind) -> LabKind:
    """Add ``kind``; the same one again is harmless, another under a taken name is refused."""
    known = KINDS.get(kind.name)
    if known is not None and known != kind:
        raise ValueError(f"a lab kind named {kind.name!r} is registered already")
    KINDS[kind.name] = kind
    return kind


def kind_named(name: str) -> LabKind:
    return KINDS[name]


def kinds_phrase() -> str:
    """'lighting' or 'colour' (all the registered kinds, for messages)."""
    names = [repr(k) for k in KINDS]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1]


def interface_kinds() -> str:
    """'lighting' (the kinds whose labs have interface profiles, for messages)."""
    names = [k.name for k in KINDS.values() if k.interface]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def example_kinds() -> str:
    """'lighting' or 'colour' (the kinds ``glgrade init`` can write an example lab of, for messages)."""
    names = [repr(k.name) for k in KINDS.values() if k.example]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1]


# -- lighting ------------------------------------------------------------------------

_VARY = {"lights", "material"}


def _lighting_check(t: CheckTable, common: dict) -> LightingCheck:
    check = LightingCheck(
        **common,
        program=t.get("program", str, default=None),
        scene=t.get("scene", str, default=None),
        term=t.get("term", str, default="full"),
        vary=t.str_list("vary"),
    )
    if check.program not in t.program_names:
        raise t.error("program", f"must name one of the lab's programs {sorted(t.program_names)}")
    if not check.scene:
        raise t.error("scene", "is required for a lighting check")
    if check.term not in TERMS:
        raise t.error("term", f"must be one of {', '.join(TERMS)}")
    if not t.scene_exists(check.scene):
        t.problem("scene", f"no scene file {check.scene}.toml under scenes/ (or more than one){t.scene_hint(check.scene)}")
    for v in check.vary:
        if v not in _VARY:
            raise t.error("vary", f"{v!r} is not one of {sorted(_VARY)}")
    if check.vary and not check.hidden:
        raise t.error("vary", "only hidden checks vary their scene")
    return check


# -- colour --------------------------------------------------------------------------


def _colour_check(t: CheckTable, common: dict) -> ColourCheck:
    if not t.tolerance_written:
        common = {**common, "tolerance": None}  # none written: the function's own thresholds (colour/compare.py)
    return ColourCheck(**common, function=t.get("function", str))


register(LabKind(
    "lighting", frozenset({"program", "scene", "term", "vary"}), _lighting_check,
    grader="grader.grading.lighting:LightingGrader",
    reference_submission="grader.diagnose.submission:write_reference_submission",
    catalogue=str(Path("mutants", "catalogue.toml")), programs=True, interface=True,
    static_problems="grader.diagnose.lab_problems:lighting_problems",
    example="grader.commands.course:lighting_example",
))
register(LabKind(
    "colour", frozenset({"function"}), _colour_check,
    grader="grader.grading.colour_lab:ColourGrader",
    reference_submission="grader.colour.diagnosis:write_reference_submission",
    catalogue=str(Path("colour", "mutants.toml")),
    static_problems="grader.colour.diagnosis:lab_problems",
    example="grader.commands.course:colour_example",
))
