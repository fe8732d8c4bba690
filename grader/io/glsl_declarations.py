"""What a GLSL source declares: uniforms (struct fields and arrays expanded), attributes, outputs.

Read from the text, before any compiler: a compiler removes what a program
never uses, so only the source says what a student *meant* to read.  The
reader knows the declaration forms courses write (``uniform Light
lights[MAX_LIGHTS];`` with a ``#define`` or ``const int`` size,
``uniform vec4 a, b, c;``, ``layout(location = 0) in vec3 aPos;``, GLSL 1.x
``attribute``, precision qualifiers) and the built-in state a GLSL 1.x
shader reads (``gl_LightSource``, ``gl_FrontMaterial``, ...).  The source is
parsed with tree-sitter-glsl (io/glsl_ast.py); a file the grammar cannot read
is read by the regular expressions below instead (what glgrade did before it
had a parser), and a declaration neither can follow is listed in ``unread``
rather than guessed at.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, replace

_COMMENTS = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
_DEFINE = re.compile(r"^[ \t]*#[ \t]*define[ \t]+([A-Za-z_]\w*)[ \t]+(\d+)[ \t]*$", re.M)
_CONST = re.compile(r"\bconst\s+(?:(?:highp|mediump|lowp)\s+)?int\s+([A-Za-z_]\w*)\s*=\s*(\d+)\s*;")
_STRUCT = re.compile(r"\bstruct\s+([A-Za-z_]\w*)\s*\{([^{}]*)\}\s*;")
_PRECISION = r"(?:(?:highp|mediump|lowp)\s+)?"
_LAYOUT = r"(?:layout\s*\([^)]*\)\s*)?"
_QUALIFIERS = r"(?:(?:flat|smooth|noperspective|centroid|invariant)\s+)*"
_DECL = re.compile(
    _LAYOUT + _QUALIFIERS + r"\b(?P<storage>uniform|in|attribute|out|varying)\s+" + _PRECISION
    + r"(?P<type>[A-Za-z_]\w*)\s+(?P<names>[^;{}()]+);")
_BLOCK = re.compile(_LAYOUT + r"\buniform\s+([A-Za-z_]\w*)\s*\{")
_NAME = re.compile(r"^\s*([A-Za-z_]\w*)\s*(?:\[\s*([A-Za-z_]\w*|\d+)\s*\])?\s*(?:=.*)?$", re.S)
BUILTIN_STATE = ("gl_LightSource", "gl_FrontMaterial", "gl_BackMaterial", "gl_LightModel", "gl_FrontLightProduct",
                 "gl_FrontLightModelProduct", "gl_ModelViewMatrix", "gl_ProjectionMatrix",
                 "gl_ModelViewProjectionMatrix", "gl_NormalMatrix", "gl_Vertex", "gl_Normal", "ftransform")
# (gl_FragColor and gl_FrontColor are outputs every GLSL 1.x shader may write, not state it reads.)
_BUILTIN = re.compile(r"\b(" + "|".join(BUILTIN_STATE) + r")\b")


@dataclass(frozen=True)
class Declared:
    name: str  # as glUniform would name it: "lights[0].ambient", "material.diffuse", "aPos"
    type: str
    storage: str  # "uniform", "attribute" (vertex in), "output" (fragment out)
    file: str
    line: int
    array: bool = False  # one element of an array (name ends with [k] or holds [k].)


@dataclass(frozen=True)
class Declarations:
    items: tuple[Declared, ...]
    builtins: tuple[str, ...] = ()  # built-in state names the source reads
    unread: tuple[str, ...] = ()  # declarations this reader could not follow (uniform blocks)
    version: str = ""

    def of(self, storage: str) -> dict[str, Declared]:
        return {d.name: d for d in self.items if d.storage == storage}

    def merged(self, other: "Declarations") -> "Declarations":
        return Declarations(self.items + other.items, tuple(dict.fromkeys(self.builtins + other.builtins)),
                            self.unread + other.unread, self.version or other.version)


def _sizes(text: str) -> dict[str, int]:
    sizes = {m.group(1): int(m.group(2)) for m in _DEFINE.finditer(text)}
    sizes.update({m.group(1): int(m.group(2)) for m in _CONST.finditer(text)})
    return sizes


def _fields(body: str, sizes: dict[str, int]) -> list[tuple[str, str, int | None]]:
    out = []
    for stmt in body.split(";"):
        stmt = re.sub(r"\b(?:highp|mediump|lowp)\b", "", stmt).strip()
        if not stmt:
            continue
        typ, _, names = stmt.partition(" ")
        for part in names.split(","):
            m = _NAME.match(part)
            if m:
                size = m.group(2)
                out.append((m.group(1), typ, None if size is None else int(sizes.get(size, size) if not size.isdigit() else size)))
    return out


def read_declarations(text: str, file: str, stage: str) -> Declarations:
    """The uniforms, attributes (vertex stage) and outputs (fragment stage) ``text`` declares."""
    try:
        from .glsl_ast import parse

        tree = parse(text, file)
    except ImportError:  # tree-sitter not installed: the regular expressions' reading
        tree = None
    if tree is not None and tree.ok:
        return _from_tree(tree, file, stage)
    return _read_by_patterns(text, file, stage)


_STORAGE = {"uniform", "in", "attribute", "out", "varying"}


def _from_tree(tree, file: str, stage: str) -> Declarations:
    """``read_declarations`` from a parsed file."""
    top = []  # top-level nodes, through #ifdef/#if blocks
    todo = list(tree.root.named_children)
    while todo:
        n = todo.pop(0)
        if n.type.startswith("preproc_if") or n.type in ("preproc_else", "preproc_elif"):
            todo[:0] = n.named_children
        else:
            top.append(n)
    sizes: dict[str, int] = {}
    version = ""
    for n in top:
        if n.type == "preproc_def":
            name, arg = n.field("name"), n.field("value")
            if name is not None and arg is not None and arg.text.strip().isdigit():
                sizes[name.text] = int(arg.text.strip())
        elif n.type == "preproc_call" and n.field("directive") is not None \
                and n.field("directive").text.replace(" ", "").replace("\t", "") == "#version" and not version:
            version = (n.field("argument").text.strip() if n.field("argument") is not None else "")
        elif n.type == "declaration" and n.text.lstrip().startswith("const"):
            for d in n.named_children:
                if d.type == "init_declarator" and d.field("value") is not None \
                        and d.field("value").text.strip().isdigit():
                    sizes[d.field("declarator").text] = int(d.field("value").text.strip())

    def size_of(node, unread, line):
        """An array declarator's size (None: not an array)."""
        if node.type != "array_declarator":
            return None
        size = node.field("size")
        if size is None:
            unread.append(f"{file}:{line}: array size of {node.field('declarator').text}")
            return 1
        text = size.text.strip()
        if text.isdigit():
            return int(text)
        if text in sizes:
            return sizes[text]
        unread.append(f"{file}:{line}: array size {text!r} of {node.field('declarator').text}")
        return 1

    structs: dict[str, list] = {}
    unread: list[str] = []
    for n in top:
        spec = n if n.type == "struct_specifier" else next((c for c in n.named_children
                                                             if c.type == "struct_specifier"), None)
        if spec is None or spec.field("name") is None or spec.field("body") is None:
            continue
        fields = []
        for f in spec.field("body").named_children:
            if f.type != "field_declaration":
                continue
            typ = f.field("type")
            for d in f.named_children:
                if d.type == "field_identifier":
                    fields.append((d.text, typ.text, None))
                elif d.type == "array_declarator":
                    fields.append((d.field("declarator").text, typ.text, size_of(d, unread, f.line)))
        structs[spec.field("name").text] = fields

    items: list[Declared] = []

    def add(name, typ, storage, line, array, depth=0):
        if typ in structs and depth < 4:
            for fname, ftyp, fsize in structs[typ]:
                expand(f"{name}.{fname}", ftyp, fsize, storage, line, array, depth + 1)
        else:
            items.append(Declared(name, typ, storage, file, line, array))

    def expand(name, typ, size, storage, line, array=False, depth=0):
        if size is None:
            add(name, typ, storage, line, array, depth)
        else:
            for k in range(min(size, 64)):
                add(f"{name}[{k}]", typ, storage, line, True, depth)

    for n in top:
        if n.type != "declaration":
            continue
        words = {c.type for c in n.children} | {c.text for c in n.children if c.type == "type_qualifier"}
        storage = next((w for w in ("uniform", "in", "attribute", "out", "varying") if w in words), None)
        if storage is None:
            continue
        if any(c.type == "field_declaration_list" for c in n.named_children):
            if storage == "uniform":
                block = next((c.text for c in n.named_children if c.type == "identifier"), "?")
                unread.append(f"{file}: uniform block {block} (blocks are not bound by name)")
            continue
        if storage in ("in", "attribute"):
            if stage != "vertex":
                continue
            storage = "attribute"
        elif storage in ("out", "varying"):
            if stage != "fragment" or storage == "varying":
                continue
            storage = "output"
        typ = n.field("type")
        if typ is None:
            continue
        for d in n.named_children:
            target = d.field("declarator") if d.type == "init_declarator" else d
            if target is None:
                continue
            if target.type == "identifier":
                expand(target.text, typ.text, None, storage, n.line)
            elif target.type == "array_declarator":
                expand(target.field("declarator").text, typ.text, size_of(target, unread, n.line), storage, n.line)
    builtins = tuple(dict.fromkeys(x.text for x in tree.root.walk()
                                   if x.type == "identifier" and x.text in BUILTIN_STATE))
    return Declarations(tuple(items), builtins, tuple(unread), version)


def _read_by_patterns(text: str, file: str, stage: str) -> Declarations:
    """The regular expressions' reading, for a file the grammar cannot parse."""
    clean = _COMMENTS.sub(lambda m: "\n" * m.group(0).count("\n"), text)
    sizes = _sizes(clean)
    structs = {m.group(1): _fields(m.group(2), sizes) for m in _STRUCT.finditer(clean)}
    body = _STRUCT.sub(lambda m: "\n" * m.group(0).count("\n"), clean)
    # Preprocessor lines declare nothing (#define attribute in: a course's prelude makes GLSL ES
    # 1.00 words mean 3.00's), and read as declarations they would swallow the next lines.
    body = re.sub(r"(?m)^[ \t]*#.*$", "", body)
    unread = []
    for m in _BLOCK.finditer(body):
        unread.append(f"{file}: uniform block {m.group(1)} (blocks are not bound by name)")
    items: list[Declared] = []

    def add(name, typ, storage, line, array, depth=0):
        if typ in structs and depth < 4:
            for fname, ftyp, fsize in structs[typ]:
                expand(f"{name}.{fname}", ftyp, fsize, storage, line, array, depth + 1)
        else:
            items.append(Declared(name, typ, storage, file, line, array))

    def expand(name, typ, size, storage, line, array=False, depth=0):
        if size is None:
            add(name, typ, storage, line, array, depth)
        else:
            for k in range(min(size, 64)):
                add(f"{name}[{k}]", typ, storage, line, True, depth)

    version = ""
    vm = re.search(r"^\s*#\s*version\s+([^\n]+)", clean, re.M)
    if vm:
        version = vm.group(1).strip()
    for m in _DECL.finditer(body):
        storage = m.group("storage")
        line = body.count("\n", 0, m.start()) + 1
        if storage in ("in", "attribute"):
            if stage != "vertex":
                continue
            storage = "attribute"
        elif storage in ("out", "varying"):
            if stage != "fragment" or storage == "varying":
                continue
            storage = "output"
        for part in m.group("names").split(","):
            n = _NAME.match(part)
            if not n:
                unread.append(f"{file}:{line}: {part.strip()}")
                continue
            size = n.group(2)
            size = None if size is None else int(size) if size.isdigit() else sizes.get(size)
            if n.group(2) is not None and size is None:
                unread.append(f"{file}:{line}: array size {n.group(2)!r} of {n.group(1)}")
                size = 1
            expand(n.group(1), m.group("type"), size, storage, line)
    builtins = tuple(dict.fromkeys(m.group(1) for m in _BUILTIN.finditer(body)))
    return Declarations(tuple(items), builtins, tuple(unread), version)


def read_declarations_after(prelude: str, text: str, file: str, stage: str) -> Declarations:
    """read_declarations of ``text`` compiled after ``prelude`` (what a course's application puts
    first, interface profiles' ``prelude``): the prelude's #defines size the file's arrays, and
    what the prelude declares is said to be the prelude's, on its own lines, not the file's."""
    if not prelude:
        return read_declarations(text, file, stage)
    if not prelude.endswith("\n"):
        prelude += "\n"
    offset = prelude.count("\n")
    both = read_declarations(prelude + text, file, stage)
    where = f"the {stage} prelude"
    items = tuple(replace(d, file=where) if d.line <= offset else replace(d, line=d.line - offset)
                  for d in both.items)
    return replace(both, items=items)
