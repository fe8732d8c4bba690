"""Repair operators: small edits of a student's own GLSL, each a hypothesis about the fault.

An operator reads a parsed file (io/glsl_ast.py) and proposes ``Edit``s: drop a factor,
negate a vector, wrap a value in max(x, 0.0), use another material colour, treat a
directional light as one... Nothing here decides anything: an edit becomes a *cause* only
when grading/repair.py has compiled it, rendered it and seen the failing checks pass and
no passing check break.  Then the operator's ``undoes`` says which catalogue mistakes or
behaviour families that verified edit confirms, and ``names`` the mistake it is when the
catalogue has no entry for it.

Operators are registered here (``@operator``); the ones that are patterns (which field
names are interchangeable, which wrappers to try) are data in
reference_shaders/mutants/repairs.toml, beside the catalogue of the mistakes they undo.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable, Iterator, Optional

from ..io import toml_cache
from ..io.glsl_ast import GlslTree, Node, Statement
from ..io.locations import reference_dirs
from ..model.errors import LabError


@dataclass(frozen=True)
class Span:
    start: int  # byte offsets in the file
    end: int
    text: str  # what replaces data[start:end]


@dataclass(frozen=True)
class Edit:
    """One proposed change of one file: one or more spans replaced (``lights[0]`` -> ``lights[i]``
    everywhere in a loop is one edit), shown at the first span's line."""

    file: str
    operator: str
    spans: tuple[Span, ...]
    line: int
    column: int
    before: str  # the code replaced (the first span's)
    after: str  # what replaces it
    change: str  # the change in words, naming the code ("removing the factor `ndl`")
    statement: int = -1  # the index of the enclosing statement (GlslTree.statements), -1 outside one

    def apply(self, data: bytes) -> bytes:
        for s in sorted(self.spans, key=lambda s: s.start, reverse=True):
            data = data[:s.start] + s.text.encode("utf-8") + data[s.end:]
        return data

    def overlaps(self, other: "Edit") -> bool:
        return self.file == other.file and any(a.start < b.end and b.start < a.end
                                               for a in self.spans for b in other.spans)


@dataclass(frozen=True)
class Operator:
    id: str
    kind: str  # the kind of change, without the code ("a factor of this line is one too many")
    generate: Callable[[GlslTree, "Patterns"], Iterator[Edit]] = field(repr=False)
    undoes: tuple[str, ...] = ()  # mistake / family ids a verified edit of this kind confirms
    names: Optional[tuple[str, str]] = None  # (id, message): the mistake it is, when it has no catalogue entry
    prior: float = 0.0  # how often an edit of this kind is the fix, in the ranking


OPERATORS: dict[str, Operator] = {}


def operator(id: str, kind: str, *, undoes=(), names=None, prior: float = 0.0):
    """Register a repair operator: a generator of Edits over a parsed file."""
    def register(fn):
        OPERATORS[id] = Operator(id, kind, fn, tuple(undoes), names, prior)
        return fn
    return register


# -- the patterns (data) -----------------------------------------------------------------

_PATTERN_KEYS = {"field_groups", "wrap", "operator"}


@dataclass(frozen=True)
class Wrap:
    id: str
    around: str  # "dot": a dot() call; "dot-argument"; "output": an output's assigned value
    template: str  # "max({x}, 0.0)"
    kind: str
    undoes: tuple[str, ...] = ()


@dataclass(frozen=True)
class Patterns:
    field_groups: tuple[tuple[str, ...], ...]
    wraps: tuple[Wrap, ...]
    undoes: dict  # operator id -> catalogue/family ids (the data's additions)


def patterns_path():
    for d in reversed(reference_dirs()):
        p = d / "mutants" / "repairs.toml"
        if p.is_file():
            return p
    raise LabError("reference_shaders/mutants/repairs.toml is missing")


@lru_cache(maxsize=1)
def load_patterns() -> Patterns:
    path = patterns_path()
    try:
        data = toml_cache.loads(path.read_text(encoding="utf-8"))
    except toml_cache.TOMLSyntaxError as exc:
        raise LabError(f"{path}: {exc}") from None
    unknown = set(data) - _PATTERN_KEYS
    if unknown:
        raise LabError(f"{path}: unknown keys {sorted(unknown)}")
    wraps = tuple(Wrap(w["id"], w["around"], w["template"], w["kind"], tuple(w.get("undoes", ())))
                  for w in data.get("wrap", ()))
    for w in wraps:
        if w.around not in _WRAP_SITES or "{x}" not in w.template:
            raise LabError(f"{path}: wrap {w.id}: around must be one of {sorted(_WRAP_SITES)} and the "
                           "template must contain {x}")
    return Patterns(tuple(tuple(g) for g in data.get("field_groups", ())), wraps,
                    {o["id"]: tuple(o.get("undoes", ())) for o in data.get("operator", ())})


# -- helpers -----------------------------------------------------------------------------

def _edit(tree: GlslTree, op: str, node: Node, after: str, change: str, extra: tuple[Span, ...] = ()) -> Edit:
    return Edit(tree.file, op, (Span(node.start, node.end, after), *extra), node.line, node.column, node.text,
                after, change)


def _in_body(node: Node) -> bool:
    """Inside a function body, and not in a loop header or an array index (edits there change
    which lights are looped over, or hang a draw: not a lighting fix)."""
    body = False
    for a in node.ancestors():
        if a.type == "subscript_expression":
            return False
        if a.type in ("for_statement",) and node.start < (a.field("body").start if a.field("body") else a.end):
            return False
        if a.type == "compound_statement":
            body = True
    return body


def _calls(tree: GlslTree, names: set[str]) -> Iterator[tuple[Node, str, list[Node]]]:
    for n in tree.root.walk():
        if n.type == "call_expression":
            fn = n.field("function")
            args = n.field("arguments")
            if fn is not None and fn.text in names and args is not None and _in_body(n):
                yield n, fn.text, args.named_children


def _short(text: str, limit: int = 48) -> str:
    text = " ".join(text.split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _paren(text: str) -> str:
    return text if re.fullmatch(r"[\w.\[\]]+|\w+\(.*\)", text) else f"({text})"


# -- the operators -----------------------------------------------------------------------

@operator("drop-factor", "a factor of this line is one too many (or the wrong one)", prior=1.0,
          undoes=("specular-times-ndotl", "emission-attenuated", "attenuation-on-directional", "leak"))
def _drop_factor(tree: GlslTree, patterns: Patterns):
    for n in tree.root.walk():
        if n.type == "binary_expression" and _in_body(n):
            op = n.field("operator")
            left, right = n.field("left"), n.field("right")
            if op is None or left is None or right is None:
                continue
            if op.text == "*":
                yield _edit(tree, "drop-factor", n, right.text, f"removing the factor `{_short(left.text)}`")
                yield _edit(tree, "drop-factor", n, left.text, f"removing the factor `{_short(right.text)}`")
            elif op.text == "/":
                yield _edit(tree, "drop-factor", n, left.text, f"removing the division by `{_short(right.text)}`")


@operator("drop-term", "a term of this sum is one too many", prior=0.6)
def _drop_term(tree: GlslTree, patterns: Patterns):
    for n in tree.root.walk():
        if n.type == "binary_expression" and _in_body(n):
            op, left, right = n.field("operator"), n.field("left"), n.field("right")
            if op is None or left is None or right is None or op.text not in "+-":
                continue
            yield _edit(tree, "drop-term", n, left.text, f"removing the term `{op.text} {_short(right.text)}`")
            if op.text == "+":
                yield _edit(tree, "drop-term", n, right.text, f"removing the term `{_short(left.text)} +`")


@operator("negate-vector", "a vector of this line points the wrong way", prior=1.0,
          undoes=("light-direction-flipped", "spot-direction-sign"))
def _negate(tree: GlslTree, patterns: Patterns):
    for call, name, args in _calls(tree, {"dot", "reflect", "normalize", "faceforward"}):
        for a in args:
            if a.type == "number_literal":
                continue
            if a.type == "unary_expression" and a.field("operator") is not None and a.field("operator").text == "-":
                inner = a.field("argument")
                yield _edit(tree, "negate-vector", a, inner.text, f"using `{_short(inner.text)}` instead of "
                            f"`{_short(a.text)}` in {name}()")
            else:
                yield _edit(tree, "negate-vector", a, f"-{_paren(a.text)}", f"negating `{_short(a.text)}` in {name}()")
    for n in tree.root.walk():
        if n.type == "binary_expression" and _in_body(n) and n.field("operator").text == "-":
            left, right = n.field("left"), n.field("right")
            if left.type != "number_literal" and right.type != "number_literal":
                yield _edit(tree, "negate-vector", n, f"{_paren(right.text)} - {_paren(left.text)}",
                            f"reversing the subtraction `{_short(n.text)}`")


@operator("swap-arguments", "the arguments of a call on this line are the wrong way round", prior=0.5)
def _swap(tree: GlslTree, patterns: Patterns):
    for call, name, args in _calls(tree, {"reflect", "cross", "step"}):
        if len(args) == 2:
            yield _edit(tree, "swap-arguments", call, f"{name}({args[1].text}, {args[0].text})",
                        f"swapping the arguments of `{_short(call.text)}`")


@operator("wrap", "a value on this line needs a guard or a normalisation", prior=0.8,
          undoes=("diffuse-not-clamped", "light-vector-not-normalized", "half-vector-not-normalized",
                  "normal-not-renormalized-fragment", "normal-not-normalized-vertex", "clamp-missing"))
def _wrap(tree: GlslTree, patterns: Patterns):
    outputs = set(tree.outputs()) | {"gl_FragColor"}
    for w in patterns.wraps:
        head = w.template.split("(")[0]
        for site in _WRAP_SITES[w.around](tree, outputs):
            parent = site.parent
            if parent is not None and parent.type == "argument_list" and parent.parent is not None \
                    and parent.parent.field("function") is not None \
                    and parent.parent.field("function").text == head:
                continue  # already wrapped so
            if site.type == "call_expression" and site.field("function").text == head:
                continue
            after = w.template.replace("{x}", site.text)
            yield Edit(tree.file, "wrap", (Span(site.start, site.end, after),), site.line, site.column, site.text,
                       after, w.kind.replace("{x}", f"`{_short(site.text)}`"))


def _dot_calls(tree: GlslTree, outputs) -> Iterator[Node]:
    for call, _, _ in _calls(tree, {"dot"}):
        yield call


def _dot_arguments(tree: GlslTree, outputs) -> Iterator[Node]:
    for call, _, args in _calls(tree, {"dot", "reflect"}):
        for a in args:
            if a.type not in ("number_literal",):
                yield a


def _output_values(tree: GlslTree, outputs) -> Iterator[Node]:
    for n in tree.root.walk():
        if n.type == "assignment_expression" and _in_body(n):
            left, right = n.field("left"), n.field("right")
            if left is not None and left.text in outputs and right is not None:
                if right.type == "call_expression" and right.field("function").text == "vec4":
                    args = right.field("arguments").named_children
                    if args:
                        yield args[0]
                else:
                    yield right


_WRAP_SITES = {"dot": _dot_calls, "dot-argument": _dot_arguments, "output": _output_values}


@operator("swap-field", "this line uses another colour or field than the term needs", prior=0.7,
          undoes=("diffuse-uses-material-specular", "diffuse-uses-material-ambient", "specular-uses-material-diffuse",
                  "ambient-uses-material-diffuse", "diffuse-uses-specular"))
def _swap_field(tree: GlslTree, patterns: Patterns):
    for n in tree.root.walk():
        if n.type == "field_expression" and _in_body(n):
            f = n.field("field")
            if f is None:
                continue
            for group in patterns.field_groups:
                if f.text in group:
                    for other in group:
                        if other != f.text:
                            yield Edit(tree.file, "swap-field", (Span(f.start, f.end, other),), n.line, n.column,
                                       n.text, n.text[:f.start - n.start] + other,
                                       f"using `{_short(n.text[:f.start - n.start] + other)}` instead of "
                                       f"`{_short(n.text)}`")


@operator("loop-index", "this line reads one light where the loop means each", prior=0.9,
          names=("loop-reads-one-light", "The light loop reads one fixed light (an index written as a number) "
                 "instead of the loop's light: every light must be read with the loop variable."))
def _loop_index(tree: GlslTree, patterns: Patterns):
    for loop in tree.root.walk():
        if loop.type != "for_statement":
            continue
        init = loop.field("initializer")
        var = None
        if init is not None:
            for d in init.walk():
                if d.type == "init_declarator" or d.type == "assignment_expression":
                    target = d.field("declarator") or d.field("left")
                    if target is not None and target.type == "identifier":
                        var = target.text
                        break
        body = loop.field("body")
        if var is None or body is None:
            continue
        literal = {}
        for n in body.walk():
            if n.type == "subscript_expression":
                idx = n.field("index")
                arr = n.field("argument")
                if idx is not None and idx.type == "number_literal" and arr is not None:
                    literal.setdefault((arr.text, idx.text), []).append(idx)
        for (arr, value), nodes in literal.items():
            first = nodes[0]
            spans = tuple(Span(i.start, i.end, var) for i in nodes)
            yield Edit(tree.file, "loop-index", spans, first.line, first.column, f"{arr}[{value}]", f"{arr}[{var}]",
                       f"reading `{arr}[{var}]` instead of `{arr}[{value}]` in the loop over `{var}`")


_SHININESS = re.compile(r"[\w.\[\]]*shininess\w*|[\w.\[\]]*\bshine\w*|[\w.\[\]]*\.(?:Ns|ns)\b", re.I)


@operator("exponent", "the exponent on this line is not the material's shininess", prior=0.8,
          undoes=("shininess-ignored", "shininess-fixed", "shininess-scaled"))
def _exponent(tree: GlslTree, patterns: Patterns):
    text = tree.data.decode("utf-8", "replace")
    found = [m.group(0) for m in _SHININESS.finditer(text) if not m.group(0).startswith("//")]
    names = [n for n in dict.fromkeys(found) if not re.fullmatch(r"\w+", n) or n.lower() != "shininess"] or found
    for call, _, args in _calls(tree, {"pow"}):
        if len(args) != 2:
            continue
        e = args[1]
        for name in names[:2]:
            if e.text != name and name not in e.text:
                yield _edit(tree, "exponent", e, name, f"using `{name}` as the exponent instead of `{_short(e.text)}`")
            elif e.text != name:
                yield _edit(tree, "exponent", e, name, f"using `{name}` alone as the exponent")


@operator("drop-call", "a function applied on this line should not be", prior=0.6,
          undoes=("gamma-applied", "spot-pow-unguarded"))
def _drop_call(tree: GlslTree, patterns: Patterns):
    for call, name, args in _calls(tree, {"pow", "abs", "sqrt", "normalize", "exp"}):
        if args:
            yield _edit(tree, "drop-call", call, _paren(args[0].text),
                        f"using `{_short(args[0].text)}` without {name}()")


@operator("half-vector", "this line's highlight uses reflect(); the model asks for the half vector", prior=0.8,
          undoes=("specular-phong-reflect",))
def _half_vector(tree: GlslTree, patterns: Patterns):
    reflects = {}
    for s in tree.statements():
        for n in s.node.walk():
            if n.type == "init_declarator":
                value = n.field("value")
                if value is not None and value.type == "call_expression" and value.field("function").text == "reflect":
                    reflects[n.field("declarator").text] = value
    for call, _, args in _calls(tree, {"dot"}):
        if len(args) != 2:
            continue
        for r, v in ((args[0], args[1]), (args[1], args[0])):
            rc = r if r.type == "call_expression" and r.field("function").text == "reflect" else reflects.get(r.text)
            if rc is None:
                continue
            ra = rc.field("arguments").named_children
            if len(ra) != 2:
                continue
            i, nrm = ra
            after = f"dot({nrm.text}, normalize({_paren(v.text)} - {_paren(i.text)}))"
            yield _edit(tree, "half-vector", call, after,
                        f"using the half vector `normalize({_short(v.text)} - {_short(i.text)})` with the normal "
                        f"instead of `{_short(call.text)}`")


_POSITION = re.compile(r"(?i).*pos(ition)?\w*$")


@operator("directional-light", "this line treats a directional light (position.w = 0) as a point", prior=1.2,
          names=("directional-light-as-point", "A directional light (position w = 0) is treated as a point at "
                 "position.xyz: for w = 0 the light vector is position.xyz itself, for w = 1 it is "
                 "position.xyz - P."))
def _directional(tree: GlslTree, patterns: Patterns):
    for n in tree.root.walk():
        if n.type != "binary_expression" or not _in_body(n) or n.field("operator").text != "-":
            continue
        left, right = n.field("left"), n.field("right")
        base = _position_base(left)
        if base is None:
            continue
        after = f"({base}.w == 0.0 ? {base}.xyz : {n.text})"
        yield _edit(tree, "directional-light", n, after,
                    f"using `{base}.xyz` when `{base}.w` is 0 instead of `{_short(n.text)}`")


def _position_base(left: Node) -> Optional[str]:
    """``lights[i].position`` of ``lights[i].position.xyz`` or ``lights[i].position.xyz / lights[i].position.w``."""
    if left.type == "binary_expression" and left.field("operator").text == "/":
        left = left.field("left")
    if left.type == "parenthesized_expression" and left.named_children:
        return _position_base(left.named_children[0])
    if left.type == "field_expression" and left.field("field").text == "xyz":
        base = left.field("argument")
        if base is not None and _POSITION.match(base.text):
            return base.text
    if left.type == "call_expression" and left.field("function").text == "vec3":
        args = left.field("arguments").named_children
        if len(args) == 1 and _POSITION.match(args[0].text):
            return args[0].text
    return None


@operator("facing-test", "this line's highlight lacks the test that the light faces the surface", prior=0.5,
          undoes=("specular-no-facing-test",))
def _facing(tree: GlslTree, patterns: Patterns):
    diffuse_dots = []
    for call, _, args in _calls(tree, {"max"}):
        if args and args[0].type == "call_expression" and args[0].field("function").text == "dot":
            diffuse_dots.append(args[0].text)
    for call, _, args in _calls(tree, {"pow"}):
        for d in dict.fromkeys(diffuse_dots):
            if d in call.text:
                continue
            yield _edit(tree, "facing-test", call, f"({d} > 0.0 ? {call.text} : 0.0)",
                        f"adding the facing test `{_short(d)} > 0.0` to `{_short(call.text)}`")


def operators() -> dict[str, Operator]:
    """The registered operators, with the data's additions to what each undoes."""
    pats = load_patterns()
    return {k: (Operator(o.id, o.kind, o.generate, o.undoes + pats.undoes.get(k, ()), o.names, o.prior)
                if k in pats.undoes else o) for k, o in OPERATORS.items()}


def candidates(tree: GlslTree) -> list[Edit]:
    """Every edit every operator proposes for ``tree``, each once, with its enclosing statement."""
    pats = load_patterns()
    statements = tree.statements()
    starts = [(s.node.start, s.node.end, i) for i, s in enumerate(statements)]
    seen, out = set(), []
    for op in OPERATORS.values():
        for e in op.generate(tree, pats):
            key = (e.spans, e.file)
            if key in seen or e.after == e.before:
                continue
            seen.add(key)
            first = e.spans[0]
            inner = [i for s, t, i in starts if s <= first.start and first.end <= t]
            # the innermost enclosing statement (an if's condition inside a statement wins)
            idx = min(inner, key=lambda i: statements[i].node.end - statements[i].node.start) if inner else -1
            out.append(Edit(e.file, e.operator, e.spans, e.line, e.column, e.before, e.after, e.change, idx))
    return out


# -- where to look first: the slices of the terms -------------------------------------------

TERM_WORDS = {
    "ambient": ("ambient",),
    "diffuse": ("diffuse",),
    "specular": ("specular", "shininess"),
    "emission": ("emission", "emissive"),
}


def term_slice(statements: list[Statement], term: str, forward: bool = True) -> set[int]:
    """The statements that can change ``term``'s contribution: those reading the term's inputs
    (by name), what they read (backward) and what reads them on the way to the output (forward).
    Name-based and flow-insensitive: it ranks candidates, it proves nothing."""
    if term not in TERM_WORDS:
        return set(range(len(statements)))
    words = TERM_WORDS[term]
    seeds = {i for i, s in enumerate(statements) if any(w in u.lower() for u in s.uses for w in words)
             or any(w in s.node.text.lower() for w in words)}
    defs_of: dict[str, set[int]] = {}
    uses_of: dict[str, set[int]] = {}
    for i, s in enumerate(statements):
        for d in s.defs:
            defs_of.setdefault(d, set()).add(i)
        for u in s.uses:
            uses_of.setdefault(u, set()).add(i)
    out = set(seeds)
    todo = list(seeds)
    while todo:  # backward: what the seeds read
        i = todo.pop()
        for u in statements[i].uses - statements[i].defs:
            for j in defs_of.get(u, ()):
                if j not in out:
                    out.add(j)
                    todo.append(j)
    if not forward:
        return out
    forward = set(seeds)
    todo = list(seeds)
    while todo:  # forward: what the seeds feed
        i = todo.pop()
        for d in statements[i].defs:
            for j in uses_of.get(d, ()):
                if j not in forward:
                    forward.add(j)
                    todo.append(j)
    return out | forward
