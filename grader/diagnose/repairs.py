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
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Callable, Iterator, Optional

from ..io import toml_cache
from ..io.glsl_ast import GlslTree, Node, Statement
from ..io.locations import reference_dirs
from ..model.errors import LabError
from ..model.message import N_, Message, joined, literal, say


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
    # Where the edit lies: "pow#1" is inside the second argument (the exponent) of a pow() call,
    # innermost call first; and the enclosing statement as edited.  What a verified edit
    # confirms of a named mistake is read from these (the [[confirm]] rules of repairs.toml).
    sites: tuple[str, ...] = ()
    statement_after: str = ""
    undoes: tuple[str, ...] = ()  # what this edit confirms beyond its operator's (a wrap's, a term's own)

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
    kind: str  # the change, without the code ("removing one factor of this line"): what was verified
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

_PATTERN_KEYS = {"field_groups", "wrap", "operator", "term", "confirm", "constants", "rewrite"}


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
    terms: tuple = ()  # the lighting equation's terms, for add-term: {absent, code, code4, where}
    confirms: tuple = ()  # (ids regex, sites, mentions regex, operators): what a verified edit confirms
    constants: tuple = ()  # (kind, values...): literals that stand for one another
    rewrites: tuple = ()  # (id, compiled find, replace, kind, undoes): a model's textbook pieces


def patterns_path():
    for d in reversed(reference_dirs()):
        p = d / "mutants" / "repairs.toml"
        if p.is_file():
            return p
    raise LabError("reference_shaders/mutants/repairs.toml", "-", "file not found")


@lru_cache(maxsize=1)
def load_patterns() -> Patterns:
    path = patterns_path()
    try:
        data = toml_cache.loads(path.read_text(encoding="utf-8"))
    except toml_cache.TOMLSyntaxError as exc:
        raise LabError(str(path), "-", f"not valid TOML: {exc}") from None
    unknown = set(data) - _PATTERN_KEYS
    if unknown:
        raise LabError(str(path), "-", f"unknown keys {sorted(unknown)}")
    wraps = tuple(Wrap(w["id"], w["around"], w["template"], w["kind"], tuple(w.get("undoes", ())))
                  for w in data.get("wrap", ()))
    for w in wraps:
        if w.around not in _WRAP_SITES or "{x}" not in w.template:
            raise LabError(str(path), f"wrap.{w.id}", f"around must be one of {sorted(_WRAP_SITES)} and the "
                           "template must contain {x}")
    terms = tuple(dict(t) for t in data.get("term", ()))
    for t in terms:
        if not {"absent", "code", "where"} <= set(t) or t["where"] not in ("per-light", "outside-loop"):
            raise LabError(str(path), "term", "a [[term]] needs absent, code and where = 'per-light' or 'outside-loop'")
    confirms = []
    for c in data.get("confirm", ()):
        unknown = set(c) - {"ids", "sites", "mentions", "operators"}
        if unknown or "ids" not in c:
            raise LabError(str(path), "confirm", "a [[confirm]] has ids and optional sites, mentions, operators "
                           f"(unknown: {sorted(unknown)})")
        confirms.append((re.compile(c["ids"]), tuple(c.get("sites", ())), re.compile(c.get("mentions", "")),
                         tuple(c.get("operators", ()))))
    constants = tuple((c.get("kind", "alternatives"), tuple(float(v) for v in c["values"]))
                      for c in data.get("constants", ()))
    rewrites = []
    for r in data.get("rewrite", ()):
        keys = {"id", "find", "replace", "kind", "undoes", "within"}
        if not {"id", "find", "replace", "kind"} <= set(r) or set(r) - keys:
            raise LabError(str(path), "rewrite", "a [[rewrite]] has id, find, replace, kind and optional undoes, within")
        try:
            rewrites.append((r["id"], re.compile(r["find"]), r["replace"], r["kind"], tuple(r.get("undoes", ())),
                             re.compile(r.get("within", ""))))
        except re.error as exc:
            raise LabError(str(path), f"rewrite.{r['id']}", f"find is not a regular expression: {exc}") from None
    return Patterns(tuple(tuple(g) for g in data.get("field_groups", ())), wraps,
                    {o["id"]: tuple(o.get("undoes", ())) for o in data.get("operator", ())}, terms,
                    tuple(confirms), constants, tuple(rewrites))


def confirms(edit: Edit, mistake: str, undoes: tuple[str, ...]) -> bool:
    """Whether a verified ``edit`` confirms the named ``mistake``: its operator undoes it, or a
    [[confirm]] rule says an edit at such a place (and reading such names once edited) does."""
    if mistake in undoes or mistake in edit.undoes:
        return True
    for ids, sites, mentions, ops in load_patterns().confirms:
        if ids.fullmatch(mistake) and (not sites or set(sites) & set(edit.sites)) \
                and (not ops or edit.operator in ops) and (mentions.search(edit.before) or mentions.search(edit.after)):
            return True
    return False


# -- helpers -----------------------------------------------------------------------------

def _edit(tree: GlslTree, op: str, node: Node, after: str, change: str, extra: tuple[Span, ...] = ()) -> Edit:
    return Edit(tree.file, op, (Span(node.start, node.end, after), *extra), node.line, node.column, node.text,
                after, change)


def _in_body(node: Node) -> bool:
    """Inside a function body or a global constant's value, and not in a loop header or an array
    index (edits there change which lights are looped over, or hang a draw: not a lighting fix)."""
    body = False
    for a in node.ancestors():
        if a.type == "subscript_expression":
            return False
        if a.type in ("for_statement",) and node.start < (a.field("body").start if a.field("body") else a.end):
            return False
        if a.type == "compound_statement":
            body = True
        if a.type == "init_declarator" and a.parent is not None and a.parent.type == "declaration" \
                and a.parent.parent is not None and a.parent.parent.type == "translation_unit" \
                and re.match(r"\s*const\b", a.parent.text):
            body = True  # const vec3 LUMA = vec3(...): a constant of the model
    return body


def reach(tree: GlslTree, functions: set[str]) -> list[tuple[int, int]]:
    """The byte ranges that can change what ``functions`` return: their bodies, the functions
    they call and the global declarations they read, transitively."""
    defs = tree.functions()
    globals_ = {}
    for n in tree.root.named_children:
        if n.type == "declaration":
            for d in n.walk():
                if d.type == "identifier" and d.parent is not None and d.parent.type in ("init_declarator",
                                                                                          "declaration"):
                    globals_[d.text] = n
    seen, todo, ranges = set(), list(functions), []
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        node = defs.get(name) or globals_.get(name)
        if node is None:
            continue
        ranges.append((node.start, node.end))
        for n in node.walk():
            if n.type == "identifier" and n.text not in seen and (n.text in defs or n.text in globals_):
                todo.append(n.text)
    return ranges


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

@operator("drop-factor", "removing one factor of this line", prior=1.0,
          undoes=("specular-times-ndotl", "emission-attenuated", "attenuation-on-directional", "leak"))
def _drop_factor(tree: GlslTree, patterns: Patterns):
    for n in tree.root.walk():
        if n.type == "binary_expression" and _in_body(n):
            op = n.field("operator")
            left, right = n.field("left"), n.field("right")
            if op is None or left is None or right is None:
                continue
            if op.text == "*":
                yield _edit(tree, "drop-factor", n, right.text, say("removing the factor `{left}`", left=_short(left.text)))
                yield _edit(tree, "drop-factor", n, left.text, say("removing the factor `{right}`", right=_short(right.text)))
            elif op.text == "/":
                yield _edit(tree, "drop-factor", n, left.text, say("removing the division by `{right}`", right=_short(right.text)))


@operator("drop-term", "removing one term of this sum", prior=0.6)
def _drop_term(tree: GlslTree, patterns: Patterns):
    for n in tree.root.walk():
        if n.type == "binary_expression" and _in_body(n):
            op, left, right = n.field("operator"), n.field("left"), n.field("right")
            if op is None or left is None or right is None or op.text not in "+-":
                continue
            yield _edit(tree, "drop-term", n, left.text, say("removing the term `{op} {right}`", op=op.text, right=_short(right.text)))
            if op.text == "+":
                yield _edit(tree, "drop-term", n, right.text, say("removing the term `{left} +`", left=_short(left.text)))


@operator("negate-vector", "turning a vector of this line the other way", prior=1.0,
          undoes=("light-direction-flipped", "spot-direction-sign"))
def _negate(tree: GlslTree, patterns: Patterns):
    for call, name, args in _calls(tree, {"dot", "reflect", "normalize", "faceforward"}):
        for a in args:
            if a.type == "number_literal":
                continue
            if a.type == "unary_expression" and a.field("operator") is not None and a.field("operator").text == "-":
                inner = a.field("argument")
                yield _edit(tree, "negate-vector", a, inner.text, say("using `{inner}` instead of `{a}` in {name}()", inner=_short(inner.text), a=_short(a.text), name=name))
            else:
                yield _edit(tree, "negate-vector", a, f"-{_paren(a.text)}", say("negating `{a}` in {name}()", a=_short(a.text), name=name))
    for n in tree.root.walk():
        if n.type == "binary_expression" and _in_body(n) and n.field("operator").text == "-":
            left, right = n.field("left"), n.field("right")
            if left.type != "number_literal" and right.type != "number_literal":
                yield _edit(tree, "negate-vector", n, f"{_paren(right.text)} - {_paren(left.text)}",
                            say("reversing the subtraction `{n}`", n=_short(n.text)))


@operator("swap-arguments", "swapping the arguments of a call on this line", prior=0.5)
def _swap(tree: GlslTree, patterns: Patterns):
    for call, name, args in _calls(tree, {"reflect", "cross", "step"}):
        if len(args) == 2:
            yield _edit(tree, "swap-arguments", call, f"{name}({args[1].text}, {args[0].text})",
                        say("swapping the arguments of `{call}`", call=_short(call.text)))
    for call, name, args in _calls(tree, {"mix"}):
        if len(args) == 3:  # the two ends of a mix() (a piecewise curve's branches)
            yield _edit(tree, "swap-arguments", call, f"mix({args[1].text}, {args[0].text}, {args[2].text})",
                        say("swapping the first two arguments of `{call}`", call=_short(call.text)))
    for call, name, args in _calls(tree, {"vec3"}):
        if len(args) == 3 and not all(a.type == "number_literal" for a in args):
            for i, j in ((0, 2), (0, 1), (1, 2)):  # two channels in each other's place
                swapped = [a.text for a in args]
                swapped[i], swapped[j] = swapped[j], swapped[i]
                yield _edit(tree, "swap-arguments", call, f"vec3({', '.join(swapped)})",
                            say("swapping channels {i} and {j} of `{call}`", i=i + 1, j=j + 1, call=_short(call.text)))


@operator("wrap", "clamping or normalising a value on this line", prior=0.8)
def _wrap(tree: GlslTree, patterns: Patterns):
    outputs = set(tree.outputs()) | {"gl_FragColor"} | set(_vertex_varyings(tree))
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
            if "{shininess}" in after:
                after = after.replace("{shininess}", shininess_names(tree)[0])
            code = "`" + _short(site.text) + "`"
            yield Edit(tree.file, "wrap", (Span(site.start, site.end, after),), site.line, site.column, site.text,
                       after, say(w.kind, x=code), undoes=w.undoes)


def _vertex_varyings(tree: GlslTree) -> list[str]:
    """A GLSL 1.10/1.20 vertex shader's ``varying``s: its outputs (in a fragment shader they are inputs)."""
    if "gl_Position" not in tree.data.decode("utf-8", "replace"):
        return []
    names = []
    for n in tree.root.named_children:
        if n.type == "declaration" and re.match(r"\s*varying\b", n.text):
            names += [c.text for c in n.named_children if c.type == "identifier"]
    return names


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


def _cutoffs(tree: GlslTree, outputs) -> Iterator[Node]:
    for n in tree.root.walk():
        if n.type in ("field_expression", "identifier") and _in_body(n) and re.search(r"(?i)cut_?off$", n.text) \
                and not (n.parent is not None and n.parent.type == "field_expression"):
            yield n


def _pow_bases(tree: GlslTree, outputs) -> Iterator[Node]:
    for call, _, args in _calls(tree, {"pow"}):
        if len(args) == 2 and args[0].type != "number_literal":
            yield args[0]


def _returns(tree: GlslTree, outputs) -> Iterator[Node]:
    for n in tree.root.walk():
        if n.type == "return_statement" and n.named_children:
            yield n.named_children[0]


def _hues(tree: GlslTree, outputs) -> Iterator[Node]:
    """The value assigned to a hue (a variable named h or hue)."""
    for n in tree.root.walk():
        if n.type not in ("init_declarator", "assignment_expression") or not _in_body(n):
            continue
        if n.type == "init_declarator":
            target, value = n.field("declarator"), n.field("value")
        else:
            target, value = n.field("left"), n.field("right")
            if n.field("operator") is None or n.field("operator").text != "=":
                continue
        if target is not None and value is not None and re.fullmatch(r"(?i)h(ue)?", target.text):
            yield value


def _dot_argument_definitions(tree: GlslTree, outputs) -> Iterator[Node]:
    """The values assigned, in the same function, to a variable that a dot() or reflect() reads:
    a light vector normalised where it is made, not where it is used."""
    for call, _, args in _calls(tree, {"dot", "reflect"}):
        function = _function_of(call)
        if function is None:
            continue
        for a in args:
            if a.type != "identifier":
                continue
            for n in function.walk():
                if n.type == "init_declarator" and n.field("declarator") is not None \
                        and n.field("declarator").text == a.text and n.field("value") is not None:
                    yield n.field("value")
                elif n.type == "assignment_expression" and n.field("left").text == a.text \
                        and n.field("operator").text == "=":
                    yield n.field("right")


_COSINE_NAME = re.compile(r"(?i)n_?dot_?[lhvr]|[nlhrv]_?d_?[lhvr]|[lnhrv]dot[lnhrv]|lambert\w*|cos\w*|dot\w*")


def _dot_values(tree: GlslTree, outputs) -> Iterator[Node]:
    """The uses of a local that holds a dot product and is named as one (``lambert``, ``ndl``,
    ``nDotH``), where a term reads it: such a value is the cosine its name says, so a clamp or an
    exponent belongs to the term that reads it.  A local named as the term (``highlight``) is
    wrapped where it is made (the "dot" sites)."""
    for name, fn in tree.functions().items():
        dots = set()
        for n in fn.walk():
            if n.type == "init_declarator" and n.field("declarator") is not None and n.field("value") is not None:
                v = n.field("value")
                while v.type == "call_expression" and v.field("function").text == "max" and v.field("arguments").named_children:
                    v = v.field("arguments").named_children[0]  # max(dot(n, h), 0.0) holds one too
                if v.type == "call_expression" and v.field("function").text == "dot" \
                        and _COSINE_NAME.fullmatch(n.field("declarator").text):
                    dots.add(n.field("declarator").text)
        for n in fn.walk():
            if n.type == "identifier" and n.text in dots and _in_body(n):
                p = n.parent
                if p is not None and p.type in ("init_declarator", "assignment_expression") \
                        and (p.field("declarator") == n or p.field("left") == n):
                    continue  # where it is written
                if p is not None and p.type == "binary_expression" and p.field("operator").text in ("<", ">", "<=", ">="):
                    continue  # a test of its sign reads it unclamped
                yield n


def _stage_inputs(tree: GlslTree) -> set[str]:
    """The names the file declares ``in`` or ``varying`` at global scope."""
    inputs = set()
    for n in tree.root.named_children:
        if n.type == "declaration" and re.match(r"\s*(?:layout\s*\([^)]*\)\s*)?(?:(?:flat|smooth)\s+)?"
                                                r"(?:in|varying)\b", n.text):
            inputs |= {c.text for c in n.named_children if c.type == "identifier"}
    return inputs


def _input_copies(tree: GlslTree, outputs) -> Iterator[Node]:
    """``vec3 n = vNormal;``: a stage input copied into a local."""
    inputs = _stage_inputs(tree)
    for n in tree.root.walk():
        if n.type == "init_declarator" and n.field("value") is not None and n.field("value").text in inputs \
                and _in_body(n):
            yield n.field("value")


_WRAP_SITES = {"dot-argument-definition": _dot_argument_definitions, "input-copy": _input_copies,
               "dot-value": _dot_values,
               "return": _returns, "hue": _hues, "dot": _dot_calls, "dot-argument": _dot_arguments, "output": _output_values, "cutoff": _cutoffs,
               "pow-base": _pow_bases}


@operator("swap-field", "using another colour or field on this line", prior=0.7,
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
                                       say("using `{n}` instead of `{n2}`", n=_short(n.text[:f.start - n.start] + other), n2=_short(n.text)))


_LOOP_INDEX_MISTAKE = N_("The light loop reads one fixed light (an index written as a number) instead of the "
                         "loop's light: every light must be read with the loop variable.")


@operator("loop-index", "reading the loop's light on this line instead of a fixed one", prior=0.9,
          names=("loop-reads-one-light", _LOOP_INDEX_MISTAKE))
def _loop_index(tree: GlslTree, patterns: Patterns):
    for loop in tree.root.walk():
        if loop.type not in ("for_statement", "while_statement", "do_statement"):
            continue
        var = _variable_of_loop(loop)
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
                       say("reading `{arr}[{var}]` instead of `{arr}[{value}]` in the loop over `{var}`", arr=arr, var=var, value=value))


_SHININESS = re.compile(r"[\w.\[\]]*shininess\w*|[\w.\[\]]*\bshine\w*|[\w.\[\]]*\.(?:Ns|ns)\b", re.I)


def shininess_names(tree: GlslTree) -> list[str]:
    """How the file can read the material's shininess: the names it uses (``material.shininess``),
    else a struct field of that name reached through each uniform (``mat.shininess``)."""
    used = []
    for n in tree.root.walk():
        if n.type in ("field_expression", "identifier") and _in_body(n) and _SHININESS.fullmatch(n.text) \
                and not (n.parent is not None and n.parent.type == "field_expression"):
            used.append(n.text)
    if used:
        return list(dict.fromkeys(used))
    text = tree.data.decode("utf-8", "replace")
    if "gl_FrontMaterial" in text:  # OpenGL's built-in state (GLSL 1.10/1.20)
        return ["gl_FrontMaterial.shininess"]
    structs = [(m.group(1), m.group(2)) for m in
               re.finditer(r"\bstruct\s+(\w+)\s*\{[^}]*?\bfloat\s+(?:\w+\s*,\s*)*(\w*shin\w*)", text, re.I)]
    plain = [m.group(1) for m in re.finditer(r"\buniform\s+(?:\w+\s+)*float\s+(\w*shin\w*)", text, re.I)]
    return plain + [f"{u}.{f}" for typ, f in structs for u in _uniform_names(tree, {typ})] or ["material.shininess"]


@operator("exponent", "using the material's shininess as this line's exponent", prior=0.8,
          undoes=("shininess-ignored", "shininess-fixed", "shininess-scaled"))
def _exponent(tree: GlslTree, patterns: Patterns):
    names = shininess_names(tree)
    for call, _, args in _calls(tree, {"pow"}):
        if len(args) != 2:
            continue
        e = args[1]
        for name in names[:2]:
            if e.text != name and name not in e.text:
                yield _edit(tree, "exponent", e, name, say("using `{name}` as the exponent instead of `{e}`", name=name, e=_short(e.text)))
            elif e.text != name:
                yield _edit(tree, "exponent", e, name, say("using `{name}` alone as the exponent", name=name))


@operator("drop-call", "removing a function applied on this line", prior=0.6,
          undoes=("gamma-applied", "spot-pow-unguarded"))
def _drop_call(tree: GlslTree, patterns: Patterns):
    for call, name, args in _calls(tree, {"pow", "abs", "sqrt", "normalize", "exp"}):
        if args:
            yield _edit(tree, "drop-call", call, _paren(args[0].text),
                        say("using `{args}` without {name}()", args=_short(args[0].text), name=name))


@operator("half-vector", "using the half vector instead of reflect() on this line", prior=0.8,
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
                        say("using the half vector `normalize({v} - {i})` with the normal instead of `{call}`", v=_short(v.text), i=_short(i.text), call=_short(call.text)))


_POSITION = re.compile(r"(?i).*pos(ition)?\w*$")


_DIRECTIONAL_MISTAKE = N_("A directional light (position w = 0) is treated as a point at position.xyz: for w = 0 "
                           "the light vector is position.xyz itself, for w = 1 it is position.xyz - P.")


@operator("directional-light", "taking a directional light's position.xyz (w = 0) as its light vector on this line", prior=1.2,
          names=("directional-light-as-point", _DIRECTIONAL_MISTAKE))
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
                    say("using `{base}.xyz` when `{base}.w` is 0 instead of `{n}`", base=base, n=_short(n.text)))


def _position_base(left: Node) -> Optional[str]:
    """``lights[i].position`` of ``lights[i].position.xyz`` or ``lights[i].position.xyz / lights[i].position.w``;
    also ``lp`` of ``lp.xyz`` where the function copied a position into ``vec4 lp``."""
    if left.type == "binary_expression" and left.field("operator").text == "/":
        left = left.field("left")
    if left.type == "parenthesized_expression" and left.named_children:
        return _position_base(left.named_children[0])
    if left.type == "field_expression" and left.field("field").text == "xyz":
        base = left.field("argument")
        if base is not None and (_POSITION.match(base.text) or _is_position_copy(base)):
            return base.text
    if left.type == "call_expression" and left.field("function").text == "vec3":
        args = left.field("arguments").named_children
        if len(args) == 1 and (_POSITION.match(args[0].text) or _is_position_copy(args[0])):
            return args[0].text
    return None


def _is_position_copy(node: Node) -> bool:
    """``lp`` in a function that declares ``vec4 lp = <a light's position>;``."""
    if node.type != "identifier":
        return False
    function = _function_of(node)
    for d in (function.walk() if function is not None else ()):
        if d.type == "init_declarator" and d.field("declarator") is not None \
                and d.field("declarator").text == node.text and d.field("value") is not None:
            decl = d.parent
            typ = decl.field("type") if decl is not None else None
            return (typ is not None and typ.text == "vec4"
                    and bool(re.fullmatch(r"(?i)[\w.\[\]]*position", d.field("value").text)))
    return False


@operator("directional-attenuation", "leaving directional lights (position.w = 0) unattenuated on this line", prior=0.5,
          undoes=("attenuation-on-directional",))
def _directional_attenuation(tree: GlslTree, patterns: Patterns):
    bases = []
    for n in tree.root.walk():
        if n.type == "field_expression" and _in_body(n) and re.search(r"(?i)pos(ition)?$", n.field("field").text) \
                and not (n.parent is not None and n.parent.type == "field_expression"
                         and n.parent.field("field").text not in ("w", "xyz")):
            bases.append(n.text)
    bases = list(dict.fromkeys(bases))[:2]
    if not bases:
        return
    for n in tree.root.walk():
        if n.type not in ("init_declarator", "assignment_expression") or not _in_body(n):
            continue
        target = n.field("declarator") if n.type == "init_declarator" else n.field("left")
        value = n.field("value") if n.type == "init_declarator" else n.field("right")
        if target is None or value is None or value.type == "number_literal" \
                or not (re.search(r"(?i)att", target.text) or re.search(r"(?i)attenuation", value.text)):
            continue
        for b in bases:
            yield _edit(tree, "directional-attenuation", value, f"({b}.w == 0.0 ? 1.0 : {_paren(value.text)})",
                        say("leaving a directional light unattenuated (1 where `{b}.w` is 0)", b=b))


_CUTOFF = re.compile(r"(?i)cut_?off|cos_?cut")
_SPOT_EXPONENT = re.compile(r"(?i)spot_?exp\w*")


def _spot_exponent_fields(tree: GlslTree) -> list[str]:
    """The light's spot exponent field: a struct field named so, or OpenGL's built-in one."""
    text = tree.data.decode("utf-8", "replace")
    fields = [m.group(1) for m in re.finditer(r"\bfloat\s+(?:\w+\s*,\s*)*(spot_?exp\w*)", text, re.I)]
    if "gl_LightSource" in text:
        fields.append("spotExponent")
    return list(dict.fromkeys(fields))


@operator("spot-exponent", "raising the spot cosine to the light's spot exponent on this line", prior=0.7,
          undoes=("spot-exponent-ignored",))
def _spot_exponent(tree: GlslTree, patterns: Patterns):
    """Inside the cone the spot factor is 1: ``pow(max(s, 0.0), light.spotExponent)`` instead of
    the 1.0 assigned or returned after the cosine ``s`` is compared with the cutoff."""
    fields = _spot_exponent_fields(tree)
    if not fields:
        return
    for cmp in tree.root.walk():
        if cmp.type != "binary_expression" or not _in_body(cmp) or cmp.field("operator").text not in ("<", ">", "<=", ">="):
            continue
        left, right = cmp.field("left"), cmp.field("right")
        if left is None or right is None:
            continue
        if _CUTOFF.search(right.text) and left.type == "identifier":
            cosine = left.text
        elif _CUTOFF.search(left.text) and right.type == "identifier":
            cosine = right.text
        else:
            continue
        function = _function_of(cmp)
        if function is None:
            continue
        bases = light_bases(function)[:2]
        for n in function.walk():
            if n.start <= cmp.start or n.type != "number_literal" or _number(n.text) != 1.0:
                continue
            holder = n.parent
            if holder is None or holder.type not in ("return_statement", "conditional_expression",
                                                     "assignment_expression", "init_declarator"):
                continue
            for base in bases:
                for f in fields:
                    after = f"pow(max({cosine}, 0.0), {base}.{f})"
                    yield _edit(tree, "spot-exponent", n, after,
                                say("using `{after}` inside the cone instead of 1", after=_short(after)))
        break


@operator("facing-test", "adding the test that the light faces the surface on this line", prior=0.5,
          undoes=("specular-no-facing-test",))
def _facing(tree: GlslTree, patterns: Patterns):
    diffuse_dots = []
    dot_names = {n.field("declarator").text for n in tree.root.walk() if n.type == "init_declarator"
                 and n.field("value") is not None and n.field("value").type == "call_expression"
                 and n.field("value").field("function").text == "dot"}
    for call, _, args in _calls(tree, {"max"}):
        if args and ((args[0].type == "call_expression" and args[0].field("function").text == "dot")
                     or args[0].text in dot_names):
            diffuse_dots.append(args[0].text)
    for call, _, args in _calls(tree, {"pow"}):
        for d in dict.fromkeys(diffuse_dots):
            if d in call.text:
                continue
            yield _edit(tree, "facing-test", call, f"({d} > 0.0 ? {call.text} : 0.0)",
                        say("adding the facing test `{d} > 0.0` to `{call}`", d=_short(d), call=_short(call.text)))


def _uniform_names(tree: GlslTree, types: set[str]) -> list[str]:
    """Global uniforms of these types, by name."""
    names = []
    for n in tree.root.named_children:
        if n.type == "declaration" and n.text.lstrip().startswith("uniform"):
            t = n.field("type")
            if t is not None and (types is None or t.text in types):
                names += [c.text for c in n.named_children if c.type == "identifier"]
    return names


def _inputs(tree: GlslTree, word: str) -> list[str]:
    """Global ``in``/``attribute``/``varying`` variables whose name contains ``word``."""
    names = []
    for n in tree.root.named_children:
        if n.type == "declaration" and re.match(r"\s*(?:layout\s*\([^)]*\)\s*)?(?:in|attribute|varying)\b", n.text):
            names += [c.text for c in n.named_children if c.type == "identifier" and word in c.text.lower()]
    return names


@operator("normal-matrix", "transforming the normal on this line by the normal matrix", prior=0.9,
          undoes=("normal-matrix-not-inverse-transpose", "normal-matrix-missing", "normal-matrix-cofactor-sign"))
def _normal_matrix(tree: GlslTree, patterns: Patterns):
    text = tree.data.decode("utf-8", "replace")
    builtin = bool(re.search(r"\bgl_(Normal|ModelViewMatrix|Vertex)\b", text))
    matrices = [m for m in _uniform_names(tree, {"mat4"})] + (["gl_ModelViewMatrix"] if builtin else [])
    nmat = _uniform_names(tree, {"mat3"}) + (["gl_NormalMatrix"] if builtin else [])
    derived = [f"transpose(inverse(mat3({m})))" for m in matrices]
    for call, _, args in _calls(tree, {"mat3"}):
        if len(args) == 1 and args[0].type in ("identifier", "binary_expression", "call_expression"):
            if not (call.parent is not None and call.parent.type == "argument_list"
                    and call.parent.parent.field("function").text == "inverse"):
                yield _edit(tree, "normal-matrix", call, f"transpose(inverse({call.text}))",
                            say("using the inverse transpose of `{call}`", call=_short(call.text)))
            for m in nmat[:2] + derived[:2]:
                if m != call.text and m not in call.text:
                    yield _edit(tree, "normal-matrix", call, m,
                                say("using the normal matrix `{m}` instead of `{call}`", m=_short(m), call=_short(call.text)))
    for call, _, args in _calls(tree, {"inverse"}):
        p = call.parent
        wrapped = p is not None and p.type == "argument_list" and p.parent.field("function").text == "transpose"
        if len(args) == 1 and not wrapped:
            yield _edit(tree, "normal-matrix", call, f"transpose({call.text})",
                        say("transposing `{call}`", call=_short(call.text)))
    # vec3(M * vec4(n, w)): the normal moved as a point (or as a direction by M itself)
    for call, _, args in _calls(tree, {"vec3"}):
        if len(args) == 1 and args[0].type == "binary_expression" and args[0].field("operator").text == "*":
            right = args[0].field("right")
            if right is not None and right.type == "call_expression" and right.field("function").text == "vec4":
                inner = right.field("arguments").named_children
                if len(inner) == 2 and "norm" in inner[0].text.lower():
                    m = args[0].field("left").text
                    for nm in nmat[:1] + [f"transpose(inverse(mat3({m})))"]:
                        yield _edit(tree, "normal-matrix", call, f"({nm} * {inner[0].text})",
                                    say("transforming `{inner}` by `{nm}`", inner=inner[0].text, nm=_short(nm)))
    for n in tree.root.walk():
        if n.type == "identifier" and n.text in nmat and _in_body(n):
            for d in derived:
                # only this edit says the lab leaves the shader's mat3 uniform unset
                yield replace(_edit(tree, "normal-matrix", n, d, say("deriving the normal matrix `{d}` instead of reading `{n}`", d=_short(d), n=n.text)), undoes=("normal-matrix-uniform-missing",))
    normals = set(_inputs(tree, "norm")) | ({"gl_Normal"} if builtin else set())
    for n in tree.root.walk():
        if n.type == "identifier" and n.text in normals and _in_body(n):
            p = n.parent
            if p is not None and p.type == "binary_expression" and p.field("operator").text == "*":
                continue  # already multiplied by something
            for m in nmat[:1] + derived:
                yield _edit(tree, "normal-matrix", n, f"({m} * {n.text})",
                            say("transforming `{n}` by `{m}`", n=n.text, m=_short(m)))
    for call, _, args in _calls(tree, {"vec4"}):
        if len(args) == 2 and "norm" in args[0].text.lower() and args[1].type == "number_literal" \
                and float(args[1].text.rstrip("fF") or 0) != 0.0:
            yield _edit(tree, "normal-matrix", args[1], "0.0",
                        say("giving the direction `{args}` w = 0 (no translation)", args=_short(args[0].text)))


@operator("viewer", "choosing the view vector by localViewer on this line", prior=0.6, undoes=("viewer-mode-wrong",))
def _viewer(tree: GlslTree, patterns: Patterns):
    positions = _inputs(tree, "pos") or _position_inputs(tree)
    if "localViewer" not in tree.data.decode("utf-8", "replace"):
        # no flag to read: the scene's viewer is one mode, so the edit is the other mode
        for call, _, args in _calls(tree, {"normalize"}):
            if len(args) == 1 and args[0].type == "unary_expression" and args[0].text.lstrip("-") in positions:
                yield _edit(tree, "viewer", call, "vec3(0.0, 0.0, 1.0)",
                            say("using the infinite viewer (0, 0, 1) instead of `{call}`", call=_short(call.text)))
        for call, _, args in _calls(tree, {"vec3"}):
            if [a.text.rstrip("fF") for a in args] in (["0.0", "0.0", "1.0"], ["0", "0", "1"]):
                for p in positions[:2]:
                    yield _edit(tree, "viewer", call, f"normalize(-{p})",
                                say("using the local viewer `normalize(-{p})` instead of `{call}`", p=p, call=call.text))
        return
    for call, _, args in _calls(tree, {"normalize"}):
        if len(args) == 1 and args[0].type == "unary_expression":
            yield _edit(tree, "viewer", call, f"(localViewer ? {call.text} : vec3(0.0, 0.0, 1.0))",
                        say("using `{call}` only for a local viewer, (0, 0, 1) otherwise", call=_short(call.text)))
    for call, _, args in _calls(tree, {"vec3"}):
        if [a.text.rstrip("fF") for a in args] in (["0.0", "0.0", "1.0"], ["0", "0", "1"]):
            for p in positions:
                yield _edit(tree, "viewer", call, f"(localViewer ? normalize(-{p}) : {call.text})",
                            say("using `normalize(-{p})` for a local viewer instead of `{call}` always", p=p, call=call.text))


def _position_inputs(tree: GlslTree) -> list[str]:
    """Stage inputs subtracted from a light's position (``lp.xyz - vP``): the surface point,
    whatever it is called."""
    inputs = _stage_inputs(tree)
    out = []
    for n in tree.root.walk():
        if n.type == "binary_expression" and n.field("operator").text == "-" and _in_body(n):
            right = n.field("right")
            if right is not None and right.text in inputs and _position_base(n.field("left")) is not None:
                out.append(right.text)
    return list(dict.fromkeys(out))


def _function_of(node: Node) -> Optional[Node]:
    for a in node.ancestors():
        if a.type == "function_definition":
            return a
    return None


def _loop_variable(node: Node) -> Optional[str]:
    """The variable of the innermost for or while loop around ``node``."""
    for a in node.ancestors():
        if a.type in ("for_statement", "while_statement", "do_statement"):
            return _variable_of_loop(a)
    return None


def _variable_of_loop(loop: Node) -> Optional[str]:
    """``i`` of ``for (int i = 0; ...)`` (what its initializer sets) or of ``while (i < n)`` (the
    first name its condition reads)."""
    part = loop.field("initializer") if loop.type == "for_statement" else loop.field("condition")
    if part is None:
        return None
    for d in part.walk():
        if loop.type == "for_statement" and d.type in ("init_declarator", "assignment_expression"):
            target = d.field("declarator") or d.field("left")
            if target is not None and target.type == "identifier":
                return target.text
    ids = [d.text for d in part.walk() if d.type == "identifier"]
    return ids[0] if ids else None


_LIGHT_FIELDS = re.compile(r"(?i)position|diffuse|specular|ambient|spot\w*|\w*attenuation")


def light_bases(function: Node) -> list[str]:
    """How ``function`` reads one light: ``lights[i]``, ``lt``, ``light`` (the bases of its
    ``.position``, ``.diffuse``, ... that are not the material)."""
    out = []
    for n in function.walk():
        if n.type == "field_expression" and _LIGHT_FIELDS.fullmatch(n.field("field").text or ""):
            base = n.field("argument").text
            if "material" not in base.lower():
                out.append(base)
    return [b for b in dict.fromkeys(out) if not re.search(r"(?i)mat(erial)?\b", b)]


@operator("add-term", "adding a term of the lighting equation on this line", prior=0.4,
          undoes=("ambient-missing-global", "ambient-missing-light", "emission-missing", "ambient-missing",
                  "diffuse-missing", "specular-missing"))
def _add_term(tree: GlslTree, patterns: Patterns):
    # what the functions read (a uniform declared and never read is absent all the same)
    text = "\n".join(fn.text for fn in tree.functions().values())
    if not patterns.terms:
        return
    shininess = shininess_names(tree)[0]
    for n in tree.root.walk():
        if n.type not in ("init_declarator", "assignment_expression") or not _in_body(n):
            continue
        value = n.field("value") if n.type == "init_declarator" else n.field("right")
        if value is None or "material" not in value.text.lower():
            continue
        function = _function_of(n)
        loop = _loop_variable(n)
        bases = light_bases(function) if function is not None else []
        # per light: inside the light loop, or in a function of one light (the light is its parameter)
        params = ({p.text for d in function.walk() if d.type == "parameter_declaration"
                   for p in d.named_children if p.type == "identifier"} if function is not None else set())
        per_light = loop is not None or any(b in params for b in bases)
        dots = list(dict.fromkeys(c.text for c, _, _ in _calls(tree, {"dot"}) if function is not None
                                  and function.start <= c.start < function.end))[:4]
        for t in patterns.terms:
            if (t["where"] == "per-light") != per_light:
                continue
            if t.get("requires") and not re.search(t["requires"], text):
                continue  # written in another interface's names
            for light in (bases[:2] if "{light}" in t["code"] + t["absent"] else [""]):
                if re.search(t["absent"].replace("{light}", re.escape(light)), text):
                    continue
                for dot in (dots if "{dot}" in t["code"] else [""]):
                    code = (t["code"].replace("{light}", light).replace("{dot}", dot)
                            .replace("{shininess}", shininess))
                    for form in dict.fromkeys((code, code.replace(".rgb", ""))):
                        yield Edit(tree.file, "add-term", (Span(value.start, value.end,
                                                                f"{_paren(value.text)} + {form}"),),
                                   value.line, value.column, value.text, f"{_paren(value.text)} + {form}",
                                   say("adding the term `{form}`", form=form), undoes=tuple(t.get("undoes", ())))


@operator("unused-value", "using, on this line, a value the function computes and never uses", prior=0.7,
          undoes=("ambient-missing-light", "ambient-missing", "diffuse-missing", "specular-missing",
                  "emission-missing"))
def _unused_value(tree: GlslTree, patterns: Patterns):
    """A local computed and never read (``vec3 specularProduct = ...;`` and then nothing): added
    to the sums that follow it, alone or times a float the function computed with pow()."""
    for name, fn in tree.functions().items():
        body = fn.field("body")
        if body is None:
            continue
        declared, reads, factors = {}, {}, []
        for n in body.walk():
            if n.type == "init_declarator" and n.field("declarator") is not None:
                d = n.field("declarator").text
                declared.setdefault(d, n)
                v = n.field("value")
                if v is not None and v.type == "call_expression" and v.field("function").text == "pow":
                    factors.append(d)
            elif n.type == "identifier":
                p = n.parent
                written = p is not None and ((p.type == "init_declarator" and p.field("declarator") == n)
                                             or (p.type == "assignment_expression" and p.field("left") == n
                                                 and p.field("operator").text == "="))
                if not written:
                    reads[n.text] = reads.get(n.text, 0) + 1
        unused = [d for d, n in declared.items() if not reads.get(d) and n.field("value") is not None]
        if not unused:
            continue
        for site in body.walk():
            # the sums that follow it (the terms of a colour), what a function returns, and what
            # is assigned (a sign or factor computed for a vector and never applied to it)
            if site.type == "binary_expression" and site.field("operator").text == "+":
                value = site
            elif site.type == "return_statement" and site.named_children:
                value = site.named_children[0]
            elif site.type == "assignment_expression" and site.field("operator").text == "=" \
                    and site.field("right") is not None:
                value = site.field("right")
            else:
                continue
            for d in unused:
                if declared[d].end > value.start:
                    continue
                if declared[d].parent is not None and declared[d].parent.field("type") is not None \
                        and declared[d].parent.field("type").text == "float":
                    # a factor computed and never applied (an attenuation, a spot factor)
                    yield _edit(tree, "unused-value", value, f"{d} * {_paren(value.text)}",
                                say("multiplying by `{d}` (computed, never used)", d=d))
                    continue
                for form in [d] + [f"{f} * {d}" for f in factors if f != d]:
                    yield _edit(tree, "unused-value", value, f"{_paren(value.text)} + {form}",
                                say("adding `{form}` (computed, never used)", form=form))


@operator("attenuation-formula", "using the attenuation 1 / (kc + kl d + kq d²) on this line", prior=0.4,
          undoes=("attenuation-coefficients-ignored", "attenuation-wrong-form"))
def _attenuation_formula(tree: GlslTree, patterns: Patterns):
    text = tree.data.decode("utf-8", "replace")
    fields = {}
    for key, pattern in (("kc", r"const\w*"), ("kl", r"lin\w*"), ("kq", r"quad\w*")):
        m = re.search(r"\bfloat\s+(?:\w+\s*,\s*)*(" + pattern + r")\s*[;,]", text, re.I)
        if m:
            fields[key] = m.group(1)
    if len(fields) < 3:
        return
    for n in tree.root.walk():
        if n.type not in ("init_declarator", "assignment_expression") or not _in_body(n):
            continue
        target = n.field("declarator") if n.type == "init_declarator" else n.field("left")
        value = n.field("value") if n.type == "init_declarator" else n.field("right")
        if target is None or value is None or not re.search(r"(?i)att", target.text) or value.type == "number_literal":
            continue
        function = _function_of(n)
        distances = [d.field("declarator").text for d in (function.walk() if function is not None else ())
                     if d.type == "init_declarator" and d.field("value") is not None
                     and d.field("value").type == "call_expression"
                     and d.field("value").field("function").text in ("length", "distance")]
        for light in (light_bases(function) if function is not None else [])[:2]:
            for d in distances[:2]:
                formula = (f"1.0 / ({light}.{fields['kc']} + {light}.{fields['kl']} * {d} + "
                           f"{light}.{fields['kq']} * {d} * {d})")
                yield _edit(tree, "attenuation-formula", value, formula,
                            say("using the attenuation `{formula}`", formula=_short(formula, 60)))


def _number(text: str) -> Optional[float]:
    try:
        return float(text.rstrip("fF"))
    except ValueError:
        return None


@operator("constant", "using another of the model's constants on this line", prior=0.7,
          undoes=("luminance-rec709", "srgb-gamma-2.2", "hue-wrong-unit", "hue-radians", "hue-byte"))
def _constant(tree: GlslTree, patterns: Patterns):
    literals = [n for n in tree.root.walk() if n.type == "number_literal" and _in_body(n)]
    values = [(n, _number(n.text)) for n in literals]
    for kind, group in patterns.constants:
        if kind == "set":  # a set of constants written together (luma weights): all replaced at once
            continue
        for n, v in values:
            if v is None or not any(abs(v - g) <= 1e-6 * max(1.0, abs(g)) for g in group):
                continue
            for g in group:
                if abs(v - g) > 1e-6 * max(1.0, abs(g)):
                    after = f"{g:.9g}" if "." in f"{g:.9g}" or "e" in f"{g:.9g}" else f"{g:.9g}.0"
                    yield _edit(tree, "constant", n, after, say("using {after} instead of {n}", after=after, n=n.text))
    sets = [group for kind, group in patterns.constants if kind == "set"]
    for i, group in enumerate(sets):
        found: dict[int, list] = {}  # the set's literals, by the expression that holds them together
        for n, v in values:
            if v is not None and any(abs(v - g) <= 1e-4 for g in group):
                holder = _statement_of(n)
                found.setdefault(holder.start if holder is not None else -1, []).append(
                    (n, group.index(next(g for g in group if abs(v - g) <= 1e-4))))
        for members in found.values():
            if len({k for _, k in members}) < 2:
                continue
            order = [k for _, k in members]
            if len(members) == len(group) and sorted(order) == list(range(len(group))) and order != sorted(order):
                # the set's values in another order (weights written B, G, R)
                spans = tuple(Span(n.start, n.end, f"{group[j]:.9g}") for j, (n, _) in enumerate(members))
                first = members[0][0]
                yield Edit(tree.file, "constant", spans, first.line, first.column, first.text, spans[0].text,
                           say("writing the weights {weights} in this order", weights=', '.join(f'{x:g}' for x in group)))
            for j, other in enumerate(sets):
                if j == i or len(other) != len(group):
                    continue
                spans = tuple(Span(n.start, n.end, f"{other[k]:.9g}") for n, k in members)
                first = members[0][0]
                yield Edit(tree.file, "constant", spans, first.line, first.column, first.text, spans[0].text,
                           say("using the weights {weights} instead of {old}", weights=', '.join(f'{x:g}' for x in other), old=', '.join(f'{x:g}' for x in group)))


def _statement_of(node: Node) -> Optional[Node]:
    for a in node.ancestors():
        if a.type in ("declaration", "expression_statement", "return_statement"):
            return a
    return None


@operator("interpolation", "the flat qualifier on this line's interpolated input", prior=0.5,
          undoes=("shading-not-flat",))
def _interpolation(tree: GlslTree, patterns: Patterns):
    """``in vec4 colour;`` in a fragment shader where flat shading needs ``flat in``."""
    if "gl_Position" in tree.data.decode("utf-8", "replace"):
        return  # a vertex shader: the fragment stage's qualifier decides (GLSL 4.30 on)
    for n in tree.root.named_children:
        m = re.match(r"(\s*(?:layout\s*\([^)]*\)\s*)?)(in|varying)\b", n.text) if n.type == "declaration" else None
        if m and not re.search(r"\b(flat|smooth|noperspective)\b", n.text):
            start = n.start + len(n.text[:m.start(2)].encode("utf-8"))
            yield Edit(tree.file, "interpolation", (Span(start, start, "flat "),), n.line, n.column, n.text,
                       "flat " + n.text[m.start(2):], say("declaring `{n}` flat", n=_short(n.text)))


@operator("relational", "a comparison on this line strict where it should not be, or not where it should",
          prior=0.5, undoes=("cmyk-black-division", "xyY-black-division"))
def _relational(tree: GlslTree, patterns: Patterns):
    other = {"<": "<=", "<=": "<", ">": ">=", ">=": ">"}
    for n in tree.root.walk():
        if n.type == "binary_expression" and _in_body(n) and n.field("operator").text in other:
            op = n.field("operator")
            yield Edit(tree.file, "relational", (Span(op.start, op.end, other[op.text]),), n.line, n.column,
                       n.text, n.text[:op.start - n.start] + other[op.text] + n.text[op.end - n.start:],
                       say("comparing with `{other}` instead of `{op}` in `{n}`", other=other[op.text], op=op.text, n=_short(n.text)))
    # `x == 0.0` where another value of the function is meant (`hi == lo`)
    for n in tree.root.walk():
        if n.type == "binary_expression" and _in_body(n) and n.field("operator").text in ("==", "!="):
            right = n.field("right")
            function = _function_of(n)
            if right is None or right.type != "number_literal" or function is None:
                continue
            floats = [d.field("declarator").text for d in function.walk() if d.type == "init_declarator"
                      and d.end <= n.start and d.parent is not None and d.parent.field("type") is not None
                      and d.parent.field("type").text == "float" and d.field("declarator").text != n.field("left").text]
            for f in floats[-4:]:
                yield _edit(tree, "relational", right, f, say("comparing with `{value}` instead of {right}", value=f, right=right.text))


@operator("sign", "a term of this line added where it is subtracted, or the other way", prior=0.3,
          undoes=("hls-saturation-sign",))
def _sign(tree: GlslTree, patterns: Patterns):
    for n in tree.root.walk():
        if n.type == "binary_expression" and _in_body(n) and n.field("operator").text in ("+", "-"):
            left = n.field("left")
            # only inside a sum that already subtracts: `2.0 - a + b`
            if left is None or left.type != "binary_expression" or left.field("operator").text not in ("+", "-"):
                continue
            op = n.field("operator")
            flip = "-" if op.text == "+" else "+"
            yield Edit(tree.file, "sign", (Span(op.start, op.end, flip),), n.line, n.column, n.text,
                       n.text[:op.start - n.start] + flip + n.text[op.end - n.start:],
                       say("using `{flip}` instead of `{op}` in `{n}`", flip=flip, op=op.text, n=_short(n.text)))


_HUE = re.compile(r"(?i)h(ue)?")


@operator("hue-degrees", "the hue on this line scaled to degrees (60 per sector)", prior=0.6,
          undoes=("hue-wrong-unit", "hue-radians", "hue-byte"))
def _hue_degrees(tree: GlslTree, patterns: Patterns):
    for n in tree.root.walk():
        if n.type != "assignment_expression" or not _in_body(n):
            continue
        left, op, right = n.field("left"), n.field("operator"), n.field("right")
        if left is None or op is None or right is None or not _HUE.fullmatch(left.text):
            continue
        if op.text in ("*=", "/=") and right.text != "60.0":
            yield _edit(tree, "hue-degrees", n, f"{left.text} *= 60.0",
                        say("scaling `{left}` by 60 (degrees per sector) instead of `{op} {right}`", left=left.text, op=op.text, right=_short(right.text)))
        elif op.text == "=" and right.type == "binary_expression" and right.field("operator").text == "*":
            for side in (right.field("left"), right.field("right")):
                if side is not None and side.type == "number_literal" and _number(side.text) != 60.0:
                    yield _edit(tree, "hue-degrees", side, "60.0",
                                say("scaling `{left}` by 60 (degrees per sector) instead of {side}", left=left.text, side=side.text))


@operator("rewrite", "this line's formula written as the model defines it", prior=0.6)
def _rewrite(tree: GlslTree, patterns: Patterns):
    """The [[rewrite]] patterns of repairs.toml, over each statement's text.  ``{lightness}`` in a
    replacement is each float of the function named like a lightness (``L``, ``light``, ``l``)."""
    functions = tree.functions()
    for st in tree.statements():
        text = st.node.text
        fn = functions.get(st.function)
        lightness = [d for d in _float_names(fn) if re.fullmatch(r"(?i)l|light(ness)?|lum\w*", d)] if fn else []
        for rid, find, template, kind, undoes, within in patterns.rewrites:
            if within.pattern and not within.search(st.function):
                continue
            for m in find.finditer(text):
                for light in (lightness if "{lightness}" in template else [""]):
                    try:
                        after = template.format(lightness=light, **m.groupdict())
                    except (KeyError, IndexError):
                        continue
                    start = st.node.start + len(text[:m.start()].encode("utf-8"))
                    end = st.node.start + len(text[:m.end()].encode("utf-8"))
                    yield Edit(tree.file, "rewrite", (Span(start, end, after),),
                               st.node.line + text[:m.start()].count("\n"), st.node.column, m.group(0), after,
                               say(kind, lightness=light, **{k: v or "" for k, v in m.groupdict().items()}),
                               undoes=undoes)


def _float_names(function: Node) -> list[str]:
    """The float parameters and locals of ``function``."""
    out = []
    for d in function.walk():
        if d.type == "parameter_declaration" and d.field("type") is not None and d.field("type").text == "float":
            out += [c.text for c in d.named_children if c.type == "identifier"]
        elif d.type == "init_declarator" and d.parent is not None and d.parent.field("type") is not None \
                and d.parent.field("type").text == "float" and d.field("declarator") is not None:
            out.append(d.field("declarator").text)
    return list(dict.fromkeys(out))


def _matrix_names(tree: GlslTree) -> set[str]:
    names = set()
    for n in tree.root.walk():
        if n.type in ("declaration", "parameter_declaration"):
            t = n.field("type")
            if t is not None and re.fullmatch(r"mat[234](x[234])?", t.text):
                for d in n.walk():
                    if d.type == "identifier" and d.parent is not None and d.parent.type in (
                            "declaration", "init_declarator", "parameter_declaration") and d != t:
                        names.add(d.text)
    return names


@operator("swap-operands", "swapping the factors of a product on this line", prior=0.6,
          undoes=("xyz-matrix-transposed",))
def _swap_operands(tree: GlslTree, patterns: Patterns):
    matrices = _matrix_names(tree)
    for n in tree.root.walk():
        if n.type == "binary_expression" and _in_body(n) and n.field("operator").text == "*":
            left, right = n.field("left"), n.field("right")
            is_matrix = lambda x: x.text in matrices or (x.type == "call_expression" and re.fullmatch(  # noqa: E731
                r"mat[234]|transpose|inverse", x.field("function").text or ""))
            if is_matrix(left) or is_matrix(right):
                yield _edit(tree, "swap-operands", n, f"{_paren(right.text)} * {_paren(left.text)}",
                            say("multiplying `{right} * {left}` instead of `{n}`", right=_short(right.text), left=_short(left.text), n=_short(n.text)))


@operator("guard-division", "guarding a division on this line against zero", prior=0.5,
          undoes=("hls-grey-division", "cmyk-black-division", "xyY-black-division"))
def _guard_division(tree: GlslTree, patterns: Patterns):
    for n in tree.root.walk():
        if n.type == "binary_expression" and _in_body(n) and n.field("operator").text == "/":
            a, b = n.field("left"), n.field("right")
            if b.type == "number_literal":
                continue
            yield _edit(tree, "guard-division", n, f"(abs({b.text}) < 1e-6 ? 0.0 * {_paren(a.text)} : {n.text})",
                        say("giving 0 where `{b}` is 0 instead of dividing by it", b=_short(b.text)))


@operator("factor-scope", "moving a term into or out of a factor on this line", prior=0.6,
          undoes=("emission-attenuated", "ambient-not-attenuated"))
def _factor_scope(tree: GlslTree, patterns: Patterns):
    """``a + f * (b + c)`` <-> ``f * (a + b + c)``: a term moved into or out of an attenuation or
    spot factor."""
    for n in tree.root.walk():
        if n.type != "binary_expression" or not _in_body(n):
            continue
        op = n.field("operator").text
        left, right = n.field("left"), n.field("right")
        if op == "+":
            for term, product in ((left, right), (right, left)):
                if product.type == "binary_expression" and product.field("operator").text == "*" \
                        and product.field("right").type == "parenthesized_expression":
                    inner = product.field("right").named_children[0]
                    after = f"{product.field('left').text} * ({term.text} + {inner.text})"
                    yield _edit(tree, "factor-scope", n, after,
                                say("moving `{term}` inside the factor `{product}`", term=_short(term.text), product=_short(product.field('left').text)))
        elif op == "*" and right.type == "parenthesized_expression":
            terms, todo = [], [right.named_children[0]]
            while todo:
                t = todo.pop()
                if t.type == "binary_expression" and t.field("operator").text == "+":
                    todo += [t.field("right"), t.field("left")]
                else:
                    terms.append(t)
            if len(terms) < 2:
                continue
            terms.sort(key=lambda t: t.start)
            for t in terms:
                rest = " + ".join(x.text for x in terms if x is not t and x != t)
                yield _edit(tree, "factor-scope", n, f"{t.text} + {left.text} * ({rest})",
                            say("moving `{t}` out of the factor `{left}`", t=_short(t.text), left=_short(left.text)))


_SWIZZLE = re.compile(r"[xyzw]{2,4}|[rgba]{2,4}|[stpq]{2,4}")


@operator("swizzle", "reading the components on this line in their own order", prior=0.5)
def _swizzle(tree: GlslTree, patterns: Patterns):
    for n in tree.root.walk():
        if n.type == "field_expression" and _in_body(n):
            f = n.field("field").text
            if _SWIZZLE.fullmatch(f) and len(set(f)) == len(f):
                order = "".join(sorted(f, key="xyzwrgbastpq".index))
                if order != f:
                    yield Edit(tree.file, "swizzle", (Span(n.field("field").start, n.field("field").end, order),),
                               n.line, n.column, n.text, n.field("argument").text + "." + order,
                               say("reading `.{order}` instead of `.{value}`", order=order, value=f))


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
            after = ""
            if idx >= 0:
                st = statements[idx].node
                local = [s for s in e.spans if st.start <= s.start and s.end <= st.end]
                piece = tree.data[st.start:st.end]
                for s in sorted(local, key=lambda s: s.start, reverse=True):
                    piece = piece[:s.start - st.start] + s.text.encode("utf-8") + piece[s.end - st.start:]
                after = piece.decode("utf-8", "replace")
            out.append(Edit(e.file, e.operator, e.spans, e.line, e.column, e.before, e.after, e.change, idx,
                            _sites(tree, first), after, e.undoes))
    return out


def _sites(tree: GlslTree, span: Span) -> tuple[str, ...]:
    """The calls whose arguments hold ``span``, innermost first: ("pow#1", "max#0")."""
    node = tree.root.raw.descendant_for_byte_range(span.start, max(span.start, span.end - 1))
    out = []
    while node is not None:
        parent = node.parent
        if parent is not None and parent.type == "argument_list" and parent.parent is not None:
            fn = parent.parent.child_by_field_name("function")
            args = [c for c in parent.named_children]
            if fn is not None and node in args and node.start_byte <= span.start and span.end <= node.end_byte:
                out.append(f"{tree.data[fn.start_byte:fn.end_byte].decode('utf-8', 'replace')}#{args.index(node)}")
        node = parent
    return tuple(out)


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


# -- what a verified repair says -------------------------------------------------------------

def verified(trials, diagnoses, texts: dict, show_edits: bool):
    """The Repairs of verified trials (each with ``edits`` and ``passes``, the checks it makes
    pass) and the diagnoses they confirm: the named ones a verified edit confirms, then the
    mistakes the operators themselves are.  ``texts``: file name -> the student's text."""
    from ..model.result import Diagnosis, Repair

    ops = operators()
    repairs, kept, named = [], [], []
    for trial in trials:
        for e in trial.edits:
            op = ops[e.operator]
            lines = texts[e.file].splitlines()
            excerpt = tuple((n + 1, lines[n]) for n in range(max(0, e.line - 3), min(len(lines), e.line + 2)))
            repairs.append(Repair(e.file, e.line, e.column, e.before, e.after if show_edits else None,
                                  e.change if show_edits else say(op.kind), tuple(sorted(trial.passes)), e.operator,
                                  lines[e.line - 1].strip() if e.line <= len(lines) else "", True, excerpt))
            if op.names and not any(d.id == op.names[0] for d in named):
                named.append(Diagnosis(op.names[0], literal(op.names[1]), confidence=None))
        kept += [d for d in diagnoses if d not in kept and any(confirms(e, d.id, ops[e.operator].undoes)
                                                               for e in trial.edits)]
    return repairs, tuple(kept) + tuple(d for d in named if d.id not in {k.id for k in kept})


def repair_message(repairs, diagnoses) -> Message:
    """ "phong.frag:42 `spec = pow(nh, s) * ndl;`: removing one factor of this line makes specular
    and sum-point pass." (the change itself, "removing the factor `ndl`", where the repairs carry
    it), then the mistake it confirms; a message (model/message.py), said in the report's language."""
    fixes = list(repairs[0].fixes)
    checks = fixes[0] if len(fixes) == 1 else say("{some} and {last}", some=", ".join(fixes[:-1]), last=fixes[-1])
    change = [r.change_text or say("{text}", text=r.change) for r in repairs]
    if len(repairs) == 1:
        r = repairs[0]
        text = say("{where} `{line}`: {change} makes {checks} pass.", where=r.file + ":" + str(r.line),
                   line=r.source_line, change=change[0], checks=checks)
    else:
        parts = joined([say("{where} `{line}`: {change}", where=r.file + ":" + str(r.line), line=r.source_line, change=c)
                        for r, c in zip(repairs, change)], "; ")
        text = say("Two changes together make {checks} pass: {parts}.", checks=checks, parts=parts)
    if diagnoses:
        d = diagnoses[0]
        said = d.message.rstrip()
        mistake = d.text if d.text is not None and d.text.english == said else say("{text}", text=said)
        text = joined([text, say("The mistake: {mistake} ({id})", mistake=mistake, id=d.id)])
    return text

