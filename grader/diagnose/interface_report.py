"""What a student's program declares against what the lab's interface profile expects.

Pure: it takes the declarations read from the source (io/glsl_declarations)
and, when the program linked, the names the linker kept (active), and says
for each quantity of the profile whether the program declares it (missing,
wrong type, declared but never used) and which of the program's own
uniforms and attributes the grader will never set ("extra": they stay at
zero, the usual sign of a misspelt name).  ``glgrade interface`` prints it;
``check`` turns the facts that explain a failure into its first finding.
"""
from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import Optional

from ..io.glsl_declarations import Declarations
from ..model.interface import InterfaceProfile

STATUSES = ("ok", "missing", "wrong-type", "unused", "extra", "builtin")
_COMPATIBLE = {("bool", "int"), ("int", "bool")}


@dataclass(frozen=True)
class InterfaceRow:
    quantity: Optional[str]  # None for an extra declaration
    name: str
    expected: Optional[str]  # the profile's type
    declared: Optional[str]  # the program's type
    status: str
    where: str = ""  # file:line of the declaration
    hint: str = ""
    used: bool = False  # the linked program reads it (only known when it linked)

    def sentence(self, profile: str) -> str:
        where = f" ({self.where})" if self.where else ""
        if self.status == "missing":
            what = self.quantity or self.expected
            return f"{self.name} ({what}) is not declared: the grader uploads it, the program does not read it"
        if self.status == "wrong-type":
            return (f"{self.name}{where} is declared as {self.declared}; interface {profile!r} uploads "
                    f"{self.quantity} as {self.expected}, so it is not set")
        if self.status == "unused":
            return f"{self.name}{where} is declared but never used (the compiler removed it)"
        if self.status == "extra" and (self.declared or "").startswith("sampler"):
            return (f"{self.name}{where} is a {self.declared} that interface {profile!r} does not name: the "
                    "grader gives it a texture unit of its own with a 1x1 white texture")
        if self.status == "extra":
            hint = f"; did you mean {self.hint}?" if self.hint else ""
            return (f"{self.name}{where} is a {self.declared} that interface {profile!r} does not provide: "
                    f"the grader never sets it, so it stays 0{hint}")
        return f"{self.name}: {self.status}"


@dataclass(frozen=True)
class InterfaceReport:
    profile: str
    program: str
    rows: tuple[InterfaceRow, ...]
    builtins: tuple[str, ...] = ()
    unread: tuple[str, ...] = ()
    linked: bool = True

    @property
    def problems(self) -> tuple[InterfaceRow, ...]:
        """What can make a correct-looking shader draw wrongly: wrong types, and extras it actually reads."""
        # A sampler the profile does not name is still bound (white, a unit of its own: gl/samplers.py).
        return tuple(r for r in self.rows if r.status == "wrong-type" or (
            r.status == "extra" and r.used and not (r.declared or "").startswith("sampler")))


def _index_free(name: str) -> str:
    return re.sub(r"\[\d+\]", "[*]", name)


def interface_report(profile: InterfaceProfile, program: str, declarations: Declarations,
                     active: Optional[set[str]] = None) -> InterfaceReport:
    """Compare; ``active`` is None when the program did not link (then nothing is "unused").

    One row per quantity (a light quantity's row stands for all its indices,
    judged by light 0's declaration and by any index being used), then one
    per extra declaration (arrays folded into ``name[*]``).
    """
    uniforms = declarations.of("uniform")
    attributes = declarations.of("attribute")
    declared = {**uniforms, **attributes}
    active_free = {_index_free(a) for a in active} if active is not None else None
    rows = []
    for b in profile.bindings:
        if b.builtin:
            continue
        name0 = b.glsl_name(0)
        d = declared.get(name0)
        if d is None:
            rows.append(InterfaceRow(b.quantity, b.name, b.type, None, "missing"))
            continue
        where = f"{d.file}:{d.line}"
        position_vec = b.quantity == "attribute.position" and d.type in ("vec3", "vec4")
        same = d.type == b.type or (d.type, b.type) in _COMPATIBLE or position_vec
        base = name0[:-3] if name0.endswith("[0]") else name0  # GL names an array of a basic type by its base
        used = active is not None and (name0 in active or _index_free(name0) in active_free or base in active)
        if not same:
            rows.append(InterfaceRow(b.quantity, b.name, b.type, d.type, "wrong-type", where, used=used))
        elif active is not None and not used:
            rows.append(InterfaceRow(b.quantity, b.name, b.type, d.type, "unused", where))
        else:
            rows.append(InterfaceRow(b.quantity, b.name, b.type, d.type, "ok", where, used=used))
    for key, value in profile.constants:
        # A course's switch the profile sets on every draw: it is set, never "stays 0".
        name = key.replace("{i}", "0")
        d = declared.get(name)
        shown = "constant " + (("true" if value else "false") if isinstance(value, bool) else
                               "[" + ", ".join(repr(v) for v in value) + "]" if isinstance(value, tuple) else repr(value))
        if d is None:
            rows.append(InterfaceRow(None, name, shown, None, "missing"))
            continue
        used = active is not None and (name in active or _index_free(name) in active_free)
        status = "unused" if active is not None and not used else "ok"
        rows.append(InterfaceRow(None, name, shown, d.type, status, f"{d.file}:{d.line}", used=used))
    expected = {_index_free(b.glsl_name(0)) for b in profile.bindings if not b.builtin}
    expected |= {_index_free(name.replace("{i}", "0")) for name, _ in profile.constants}
    seen = set()
    for name, d in declared.items():
        free = _index_free(name)
        if free in expected or free in seen or name.startswith("gl_"):
            continue
        seen.add(free)
        used = active is not None and (name in active or free in active_free or free.removesuffix("[*]") in active)
        # What a course's prelude declares is not the student's spelling: no "did you mean".
        close = [] if d.file.endswith(" prelude") else difflib.get_close_matches(free, sorted(expected), n=1, cutoff=0.6)
        rows.append(InterfaceRow(None, free, None, d.type, "extra", f"{d.file}:{d.line}",
                                 close[0] if close else "", used))
    return InterfaceReport(profile.name, program, tuple(rows), declarations.builtins, declarations.unread,
                           active is not None)
