"""GLSL text -> a syntax tree (tree-sitter with tree-sitter-glsl), for reading a student's code
by its structure: the statements of each function, what each assigns and reads, and the
expression sites (file, line, column) that the repair search edits (diagnose/repairs.py).

A file that does not parse cleanly is not guessed at: ``parse`` returns a tree whose
``ok`` is False and whose error line is known, and callers fall back to what needs no tree.
tree-sitter is imported when a tree is first asked for: a passing check never needs one.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Iterator, Optional


@lru_cache(maxsize=1)
def _parser():
    import warnings

    import tree_sitter
    import tree_sitter_glsl

    with warnings.catch_warnings():
        # tree-sitter-glsl 0.2 hands its grammar over as an integer pointer, which tree-sitter
        # 0.25 still takes but calls deprecated; the grammar is the same either way.
        warnings.simplefilter("ignore", DeprecationWarning)
        return tree_sitter.Parser(tree_sitter.Language(tree_sitter_glsl.language()))


class Node:
    """A tree-sitter node with its file's bytes: text, 1-based line and column."""

    __slots__ = ("raw", "source")

    def __init__(self, raw, source: "GlslTree"):
        self.raw = raw
        self.source = source

    @property
    def type(self) -> str:
        return self.raw.type

    @property
    def start(self) -> int:
        return self.raw.start_byte

    @property
    def end(self) -> int:
        return self.raw.end_byte

    @property
    def text(self) -> str:
        return self.source.data[self.start:self.end].decode("utf-8", "replace")

    @property
    def line(self) -> int:
        return self.raw.start_point[0] + 1

    @property
    def column(self) -> int:
        return self.raw.start_point[1] + 1

    @property
    def children(self) -> list["Node"]:
        return [Node(c, self.source) for c in self.raw.children]

    @property
    def named_children(self) -> list["Node"]:
        return [Node(c, self.source) for c in self.raw.named_children]

    def field(self, name: str) -> Optional["Node"]:
        c = self.raw.child_by_field_name(name)
        return Node(c, self.source) if c is not None else None

    @property
    def parent(self) -> Optional["Node"]:
        p = self.raw.parent
        return Node(p, self.source) if p is not None else None

    def walk(self) -> Iterator["Node"]:
        stack = [self.raw]
        while stack:
            n = stack.pop()
            yield Node(n, self.source)
            stack.extend(reversed(n.children))

    def ancestors(self) -> Iterator["Node"]:
        p = self.raw.parent
        while p is not None:
            yield Node(p, self.source)
            p = p.parent

    def __eq__(self, other) -> bool:
        return isinstance(other, Node) and (self.start, self.end, self.type) == (other.start, other.end, other.type)

    def __hash__(self) -> int:
        return hash((self.start, self.end, self.type))

    def __repr__(self) -> str:
        return f"Node({self.type} {self.source.file}:{self.line}:{self.column} {self.text[:40]!r})"


_ASSIGNMENTS = {"assignment_expression"}


@dataclass(frozen=True)
class Statement:
    """One simple statement of a function body: the names it assigns and the names it reads."""

    node: Node
    function: str
    defs: frozenset[str]
    uses: frozenset[str]

    @property
    def line(self) -> int:
        return self.node.line


@dataclass
class GlslTree:
    """One shader file, parsed."""

    file: str
    data: bytes
    raw: object = field(repr=False, default=None)

    @property
    def root(self) -> Node:
        return Node(self.raw.root_node, self)

    @property
    def ok(self) -> bool:
        return self.error_line is None

    @property
    def error_line(self) -> Optional[int]:
        """The first line the grammar could not read; None when the whole file parsed.  The
        grammar reads ``precision mediump float;`` as a declaration missing its name: not an error."""
        if not self.raw.root_node.has_error:
            return None
        for n in self.root.walk():
            if n.type == "ERROR":
                return n.line
            if n.raw.is_missing and not (n.parent is not None and n.parent.text.lstrip().startswith("precision")):
                return n.line
        return None

    def line_text(self, line: int) -> str:
        lines = self.data.decode("utf-8", "replace").splitlines()
        return lines[line - 1].strip() if 0 < line <= len(lines) else ""

    def functions(self) -> dict[str, Node]:
        out = {}
        for n in self.root.named_children:
            if n.type == "function_definition":
                decl = n.field("declarator")
                name = decl.field("declarator") if decl is not None else None
                if name is not None:
                    out[name.text] = n
        return out

    def statements(self) -> list[Statement]:
        """The simple statements of every function body (a compound statement's parts, an if's
        condition and branches as parts of their own), in source order."""
        out: list[Statement] = []
        for fname, fn in self.functions().items():
            body = fn.field("body")
            if body is None:
                continue
            for n in body.walk():
                if n.type in ("declaration", "expression_statement", "return_statement"):
                    out.append(Statement(n, fname, frozenset(_defs(n)), frozenset(_uses(n))))
                elif n.type in ("if_statement", "while_statement", "for_statement", "do_statement"):
                    cond = n.field("condition")
                    if cond is not None:
                        out.append(Statement(cond, fname, frozenset(), frozenset(_uses(cond))))
        out.sort(key=lambda s: s.node.start)
        return out

    def outputs(self) -> list[str]:
        """The names of the file's global ``out`` variables (its stage outputs)."""
        names = []
        for n in self.root.named_children:
            if n.type == "declaration" and any(c.type == "out" or c.text == "out" for c in n.walk()
                                                if c.type in ("out", "type_qualifier", "storage_qualifier")):
                for c in n.named_children:
                    if c.type == "identifier":
                        names.append(c.text)
        return names


def _base_identifier(n: Node) -> Optional[str]:
    while n is not None and n.type in ("field_expression", "subscript_expression", "parenthesized_expression"):
        n = n.named_children[0] if n.named_children else None
    return n.text if n is not None and n.type == "identifier" else None


def _defs(stmt: Node) -> set[str]:
    names = set()
    for n in stmt.walk():
        if n.type == "init_declarator":
            d = n.field("declarator")
            if d is not None:
                names.add(d.text)
        elif n.type == "declaration" and n == stmt:
            for c in n.named_children:
                if c.type == "identifier":
                    names.add(c.text)
        elif n.type in _ASSIGNMENTS or n.type == "update_expression":
            target = n.field("left") or n.field("argument") or (n.named_children[0] if n.named_children else None)
            base = _base_identifier(target) if target is not None else None
            if base:
                names.add(base)
    return names


def _uses(stmt: Node) -> set[str]:
    names = set()
    for n in stmt.walk():
        if n.type == "identifier":
            p = n.raw.parent
            if p is not None and p.type == "init_declarator" and p.child_by_field_name("declarator") == n.raw:
                continue
            names.add(n.text)
    return names


def parse(text: str, file: str) -> GlslTree:
    data = text.encode("utf-8")
    return GlslTree(file, data, _parser().parse(data))


def available() -> bool:
    """Whether tree-sitter and its GLSL grammar are installed."""
    try:
        _parser()
    except ImportError:
        return False
    return True
