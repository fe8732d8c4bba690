"""Interface profiles from TOML: labs/interfaces/<name>.toml, a lab's [interface] table, or any file.

A profile file (docs/interface.md, "Interface profiles", has the reference)::

    name = "learnopengl"
    description = "..."
    space = "world"            # or "eye" (default)
    lights = 1                 # room for this many lights (1 when no name has {i})
    fixed_lights = false       # true: the shader always sums `lights` lights
    state = "uniforms"         # or "builtin": OpenGL built-in state (GLSL 1.10/1.20)
    glsl_es = false            # accept GLSL ES 1.00 / 3.00 sources (WebGL)

    [assume]                   # values the course's shaders hard-code for what they never read
    global_ambient = [0, 0, 0]
    local_viewer = true

    [attributes]   position = "aPos"; normal = "aNormal"
    [matrices]     model = "model"; view = "view"; projection = "projection"
    [camera]       position = "viewPos"
    [light_model]  global_ambient = "globalAmbient"; local_viewer = "localViewer"; light_count = "numLights"
    [light]        diffuse = { name = "light.diffuse", type = "vec3" }
                   position = { name = "light.position", type = "vec3", encoding = "point" }
    [material]     shininess = "material.shininess"

Every failure is a ``ProfileError`` naming the file, the key and why.
"""
from __future__ import annotations

import difflib
import re
from dataclasses import replace
from pathlib import Path
from typing import Mapping, Optional

from ..model.errors import LabError
from ..model.interface import (ASSUMABLE, ATTRIBUTE_DEFAULTS, BUILTIN_MAX_LIGHTS, BUILTIN_NAMES, ENCODINGS,
                               LIGHT_KINDS, QUANTITIES, REFERENCE_FALLOFF, SHARED_AMBIENT, SPACES, SPOT_FALLOFFS,
                               Binding, InterfaceProfile)
from . import toml_cache
from .locations import labs_dirs

DEFAULT_PROFILE = "glgrade"
_TOP_KEYS = {"name", "description", "space", "lights", "fixed_lights", "state", "glsl_es", "assume", "constants",
             "omit", "prelude", "programs", "spot_falloff"}
_SECTIONS = {"attributes": "attribute", "matrices": "matrix", "camera": "camera", "light_model": "light_model",
             "light": "light", "material": "material"}
# Other spellings a course may reach for; giving both is mapping one quantity twice.
_ALIASES = {
    "attribute": {"vertex": "position"},
    "matrix": {"modelview": "model_view", "mvp": "model_view_projection", "normal_matrix": "normal",
               "viewprojection": "view_projection"},
    "light_model": {"ambient": "global_ambient", "num_lights": "light_count"},
    "light": {"direction": "spot_direction", "cutoff": "spot_cutoff", "exponent": "spot_exponent"},
    "material": {"shine": "shininess", "emissive": "emission"},
}
# A GLSL name with struct fields and array indices; {i} (the light's index) may stand in an
# index (lights[{i}].diffuse) or inside an identifier (light{i}_position).
_IDENT = r"(?:[A-Za-z_]|\{i\})(?:[A-Za-z0-9_]|\{i\})*"
_NAME = re.compile(rf"^{_IDENT}(\[(\{{i\}}|\d+)\])?(\.{_IDENT}(\[(\{{i\}}|\d+)\])?)*$")


class ProfileError(LabError):
    """An interface profile is invalid, or does not fit the program it is checked against."""


def interfaces_dirs() -> tuple[Path, ...]:
    """Where named profiles live: labs/interfaces/ of the course (first) and of glgrade.

    The folder holds no lab.toml, so lab discovery passes it by.
    """
    return tuple(d / "interfaces" for d in labs_dirs() if (d / "interfaces").is_dir())


def _named_profiles() -> dict[str, Path]:
    found: dict[str, Path] = {}
    for folder in interfaces_dirs():
        for p in sorted(folder.glob("*.toml")):
            found.setdefault(p.stem, p)
    return found


def builtin_profile_names() -> list[str]:
    """The profiles a lab or --interface can name (a course's own and the built-in ones)."""
    return sorted(_named_profiles())


def _fail(src, key, why):
    raise ProfileError(src, key, why)


def _unknown(src: str, where: str, table: Mapping, allowed) -> None:
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(key, sorted(allowed), n=1)
            _fail(src, where + key, "unknown key" + (f" (did you mean {close[0]!r}?)" if close else ""))


def _glsl_words_problem(name: str) -> str | None:
    """Why no program can declare ``name`` (a variable, then struct fields), or None."""
    from .glsl_words import reserved

    for n, part in enumerate(name.split(".")):
        word = re.sub(r"\[[^\]]*\]", "", part).replace("{i}", "0")
        what = reserved(word, field=n > 0)
        if what:
            return f"{word!r} is {what}: no program can declare a {'struct field' if n else 'variable'} of that name"
    return None


# A profile's name is recorded with every result graded through it and shown to students:
# a word, not a path.
_PROFILE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._+-]{0,63}$")


def _binding(src: str, where: str, quantity: str, value, builtin: bool) -> Binding:
    types, _ = QUANTITIES[quantity]
    if isinstance(value, str):
        value = {"name": value}
    if not isinstance(value, dict):
        _fail(src, where, f"must be a GLSL name or a table {{name, type, encoding}}, got {value!r}")
    _unknown(src, where + ".", value, {"name", "type", "encoding", "values", "value"})
    name = value.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        _fail(src, where + ".name", f"must be a GLSL name (struct fields with '.', light index as [{{i}}]), got {name!r}")
    if not name.startswith("gl_") and _glsl_words_problem(name):
        _fail(src, where + ".name", _glsl_words_problem(name))
    if name.startswith("gl_"):
        expected = BUILTIN_NAMES.get(quantity)
        if not builtin or expected is None or expected[0] != name:
            why = (f"built-in state is read as {expected[0]!r}" if expected else "has no built-in state")
            _fail(src, where + ".name", f"{name!r}: names starting gl_ are OpenGL's own ({quantity} {why})")
    per_light = quantity.startswith("light.")
    if "{i}" in name and not per_light:
        _fail(src, where + ".name", f"{name!r}: only light quantities have an index {{i}}")
    default_type = BUILTIN_NAMES[quantity][1] if name.startswith("gl_") else types[0]
    typ = value.get("type", default_type)
    if typ not in types:
        _fail(src, where + ".type", f"{quantity} is uploaded as {' or '.join(types)}, not {typ!r}")
    encoding = value.get("encoding")
    allowed = ENCODINGS.get(quantity)
    if encoding is not None and allowed is None:
        _fail(src, where + ".encoding", f"{quantity} has no encodings")
    if allowed is not None:
        if quantity == "light.position":
            encoding = encoding or ("homogeneous" if typ == "vec4" else "point")
            # A vec4 is OpenGL's homogeneous position, or a point whose w the course ignores.
            fits = ("homogeneous", "point") if typ == "vec4" else tuple(e for e in allowed if e != "homogeneous")
            if encoding in allowed and encoding not in fits:
                _fail(src, where + ".encoding", f"{encoding!r} does not fit a {typ} (a vec4 is homogeneous or "
                                                "point, a vec3 point, towards, from or typed)")
        encoding = encoding or allowed[0]
        if encoding not in allowed:
            _fail(src, where + ".encoding", f"must be one of {', '.join(allowed)}, got {encoding!r}")
    values = value.get("values")
    if quantity == "light.type":
        if not isinstance(values, dict) or not values:
            _fail(src, where + ".values", "light.type needs values = { directional = N, point = N, spot = N }: "
                                          "the number the course gives each kind of light it has")
        for kind, number in values.items():
            if kind not in LIGHT_KINDS:
                _fail(src, f"{where}.values.{kind}", f"not a kind of light (one of {', '.join(LIGHT_KINDS)})")
            if not isinstance(number, int) or isinstance(number, bool):
                _fail(src, f"{where}.values.{kind}", f"must be an integer, got {number!r}")
        if len(set(values.values())) != len(values):
            _fail(src, where + ".values", "two kinds of light have one number: the shader could not tell them apart")
        values = tuple((k, int(v)) for k, v in values.items())
    elif values is not None:
        _fail(src, where + ".values", "only light.type has values (a number per kind of light)")
    const = value.get("value")
    if const is not None:
        if quantity not in ATTRIBUTE_DEFAULTS:
            _fail(src, where + ".value", f"only {' and '.join(ATTRIBUTE_DEFAULTS)} are fed a stated value")
        width = {"vec2": 2, "vec3": 3, "vec4": 4}[typ]
        if not (isinstance(const, list) and len(const) == width and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) for x in const)):
            _fail(src, where + ".value", f"must be {width} numbers (a {typ}), got {const!r}")
        const = tuple(float(x) for x in const)
    return Binding(quantity, name, typ, encoding, values or (), const)


def profile_from_table(data: Mapping, src: str, default_name: Optional[str] = None) -> InterfaceProfile:
    """A profile from a parsed TOML table (a profile file, or a lab's inline [interface])."""
    _unknown(src, "", data, _TOP_KEYS | set(_SECTIONS))
    name = data.get("name", default_name)
    if not isinstance(name, str) or not name:
        _fail(src, "name", "a profile needs a name")
    if not _PROFILE_NAME.match(name):
        _fail(src, "name", f"{name!r}: a profile's name is a word of letters, digits, '.', '_', '+' and '-' "
                           "(up to 64, starting with a letter or digit)")
    space = data.get("space", "eye")
    if space not in SPACES:
        _fail(src, "space", f"must be one of {', '.join(SPACES)}, got {space!r}")
    state = data.get("state", "uniforms")
    if state not in ("uniforms", "builtin"):
        _fail(src, "state", f"must be 'uniforms' or 'builtin', got {state!r}")
    builtin = state == "builtin"
    if builtin and space != "eye":
        _fail(src, "space", "OpenGL's built-in state is in eye space")
    for key in ("fixed_lights", "glsl_es"):
        if not isinstance(data.get(key, False), bool):
            _fail(src, key, f"must be true or false, got {data[key]!r}")

    bindings: list[Binding] = []
    given: dict[str, str] = {}
    for section, prefix in _SECTIONS.items():
        table = data.get(section, {})
        if not isinstance(table, dict):
            _fail(src, section, "must be a table")
        aliases = _ALIASES.get(prefix, {})
        allowed = {q.split(".", 1)[1] for q in QUANTITIES if q.startswith(prefix + ".")}
        _unknown(src, section + ".", table, allowed | set(aliases))
        for key, value in table.items():
            quantity = f"{prefix}.{aliases.get(key, key)}"
            if quantity in given:
                _fail(src, f"{section}.{key}", f"maps {quantity} a second time (already given as {section}.{given[quantity]})")
            given[quantity] = key
            bindings.append(_binding(src, f"{section}.{key}", quantity, value, builtin))
    omit = data.get("omit", [])
    if not isinstance(omit, list) or not all(isinstance(q, str) for q in omit):
        _fail(src, "omit", "must be a list of quantity names")
    for q in omit:
        if q not in BUILTIN_NAMES:
            _fail(src, "omit", f"{q!r} is not a quantity of OpenGL's built-in state")
        if not builtin:
            _fail(src, "omit", "only an interface with state = \"builtin\" has quantities to omit "
                               "(elsewhere a quantity left unmapped is left out)")
    assumed_keys = {f"light_model.{k}" for k in (data.get("assume") or {})} | {
        f"material.{k}" for k in (data.get("assume") or {})} | {
        k.replace("_", ".", 1) for k in (data.get("assume") or {}) if k in ("light_ambient", "material_ambient")}
    if builtin:
        # The built-in state needs no names: every quantity OpenGL keeps is there, but
        # those the course's shaders do not read (omit) or hard-code (assume).
        for quantity, (glsl, typ) in BUILTIN_NAMES.items():
            if quantity not in given and quantity not in omit and quantity not in assumed_keys:
                encoding = "homogeneous" if quantity == "light.position" else ("degrees" if quantity == "light.spot_cutoff" else None)
                bindings.append(Binding(quantity, glsl, typ, encoding))

    owners: dict[str, str] = {}
    for b in bindings:
        if b.name in owners:
            _fail(src, b.quantity, f"GLSL name {b.name!r} is already mapped to {owners[b.name]}: one name carries one quantity")
        owners[b.name] = b.quantity
    indexed = [b for b in bindings if b.per_light and "{i}" in b.name]
    single = [b for b in bindings if b.per_light and "{i}" not in b.name and not b.builtin]
    if indexed and single:
        _fail(src, single[0].quantity, f"{single[0].name!r} has no light index while {indexed[0].name!r} has one")
    lights = data.get("lights", BUILTIN_MAX_LIGHTS if builtin else (None if indexed else 1))
    if lights is None:
        _fail(src, "lights", "names with {i} need the number of lights the arrays hold")
    if not isinstance(lights, int) or isinstance(lights, bool) or not 1 <= lights <= 8:
        _fail(src, "lights", f"must be an integer from 1 to 8, got {lights!r}")
    if not indexed and not builtin and lights != 1:
        _fail(src, "lights", "a single-light interface (no {i} in its names) has room for 1 light")
    if builtin and lights > BUILTIN_MAX_LIGHTS:
        _fail(src, "lights", f"OpenGL's built-in state has {BUILTIN_MAX_LIGHTS} lights")

    if space == "world":
        # The view vector of a world-space shader is camera.position - the fragment's position:
        # without the uniform every specular term is computed from a camera at the origin
        # (assume.local_viewer or a light_model.local_viewer uniform does not place it).
        if not any(b.quantity == "camera.position" for b in bindings):
            _fail(src, "camera.position", "a world-space interface needs the camera's position ([camera] position = "
                                          "\"viewPos\", say): the view vector is taken from it")
        if any(b.quantity == "matrix.model_view" for b in bindings):
            _fail(src, "matrices.model_view", "a world-space interface lights in world space: give model and view apart")
    elif any(b.quantity == "camera.position" for b in bindings):
        _fail(src, "camera.position", "in eye space the camera sits at the origin; camera.position is for space = \"world\"")

    position = next((b for b in bindings if b.quantity == "light.position"), None)
    if position is not None and position.encoding == "typed" and "light.type" not in given:
        _fail(src, "light.position.encoding", "'typed' positions need light.type, which says whether a light's "
                                             "vec3 is a point or a direction")

    assume = data.get("assume", {})
    if not isinstance(assume, dict):
        _fail(src, "assume", "must be a table")
    # assume.light_ambient is light.ambient, assume.material_ambient material.ambient
    # (assume.ambient would read as the global one)
    assumable = {(q.replace(".", "_") if q in ("light.ambient", "material.ambient") else q.split(".", 1)[1]): q
                 for q in ASSUMABLE}
    _unknown(src, "assume.", assume, set(assumable))
    assumed = []
    for key, value in assume.items():
        quantity = assumable[key]
        if quantity in given:
            _fail(src, f"assume.{key}", f"{quantity} is mapped to a uniform; it cannot also be assumed")
        if key == "local_viewer":
            if not isinstance(value, bool):
                _fail(src, "assume.local_viewer", f"must be true or false, got {value!r}")
        elif key == "light_ambient":  # light.ambient: a fraction of the light's colour
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not 0.0 <= value <= 1.0:
                _fail(src, "assume.light_ambient", f"the light ambient as a fraction of the light's colour, from 0 "
                                             f"(no ambient term) to 1, got {value!r}")
            value = float(value)
        elif key == "material_ambient":
            if value != SHARED_AMBIENT:
                _fail(src, "assume.material_ambient", f"must be {SHARED_AMBIENT!r} (the material's ambient colour is its "
                                                      f"diffuse colour), got {value!r}")
        elif not (isinstance(value, list) and len(value) in (3, 4) and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) for x in value)):
            _fail(src, f"assume.{key}", f"must be a colour [r, g, b] or [r, g, b, a], got {value!r}")
        else:
            value = tuple(float(x) for x in value)
        assumed.append((quantity, value))

    inferred = []
    if space == "world" and any(b.quantity == "camera.position" for b in bindings) and \
            "light_model.local_viewer" not in given and "light_model.local_viewer" not in dict(assumed):
        # World-space shaders that are given the camera's position compute the view direction
        # from it (normalize(viewPos - FragPos)): a local viewer.  Left to the neutral infinite
        # viewer, a correct shader failed every specular check with no word of why.
        assumed.append(("light_model.local_viewer", True))
        inferred.append("light_model.local_viewer")

    falloff = data.get("spot_falloff", REFERENCE_FALLOFF)
    if falloff not in SPOT_FALLOFFS:
        _fail(src, "spot_falloff", f"must be one of {', '.join(SPOT_FALLOFFS)}, got {falloff!r}")
    inner = next((b for b in bindings if b.quantity == "light.spot_inner_cutoff"), None)
    if inner is not None and not SPOT_FALLOFFS[falloff].inner_cone:
        _fail(src, "light.spot_inner_cutoff", f"spot_falloff {falloff!r} has no inner cone; give spot_falloff = one of "
                                              + ", ".join(f.name for f in SPOT_FALLOFFS.values() if f.inner_cone))
    if inner is None and SPOT_FALLOFFS[falloff].inner_cone:
        # Else the reference fades from an inner cone the student's shader is never given, and
        # every spot check was skipped as if the course had no spot lights.
        _fail(src, "spot_falloff", f"{falloff!r} fades between two cones; give light.spot_inner_cutoff, the name "
                                   "the course's shaders read the inner cone by")

    constants = data.get("constants", {})
    if not isinstance(constants, dict):
        _fail(src, "constants", "must be a table of uniform = value")
    fixed = []
    for key, value in constants.items():
        if not _NAME.match(key):
            _fail(src, f"constants.{key}", "must be a GLSL uniform name (a light's field with [{i}]: every light's)")
        if _glsl_words_problem(key.replace("{i}", "0")):
            _fail(src, f"constants.{key}", _glsl_words_problem(key.replace("{i}", "0")))
        if key in owners:
            _fail(src, f"constants.{key}", f"{key!r} already carries {owners[key]}")
        ok = isinstance(value, (bool, int, float)) or (isinstance(value, list) and 2 <= len(value) <= 4 and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in value))
        if not ok:
            _fail(src, f"constants.{key}", f"must be a bool, a number or a vector of 2-4 numbers, got {value!r}")
        fixed.append((key, tuple(value) if isinstance(value, list) else value))

    prelude = data.get("prelude", "")
    if isinstance(prelude, str):
        prelude = {"vertex": prelude, "fragment": prelude}
    if not isinstance(prelude, dict):
        _fail(src, "prelude", "must be the text the course's application puts before every shader, or a table "
                              f"{{ vertex = TEXT, fragment = TEXT }}, got {prelude!r}")
    _unknown(src, "prelude.", prelude, {"vertex", "fragment"})
    texts = []
    for stage in ("vertex", "fragment"):
        text = prelude.get(stage, "")
        if not isinstance(text, str) or "\x00" in text:
            _fail(src, f"prelude.{stage}", f"must be text, got {text!r}")
        texts.append(text if not text or text.endswith("\n") else text + "\n")
    prelude = (texts[0], texts[1])

    programs = data.get("programs", {})
    if not isinstance(programs, dict) or not all(isinstance(t, dict) for t in programs.values()):
        _fail(src, "programs", "must be a table of program name = { the sections whose names differ }")
    per_program = []
    for program, table in programs.items():
        if "programs" in table or "name" in table:
            _fail(src, f"programs.{program}", "a program's table gives sections and settings of its own, "
                                              "not another name or nested programs")
        # A program's table replaces the sections (and settings) it gives; the rest are the profile's.
        merged = {k: v for k, v in data.items() if k != "programs"}
        merged.update(table)
        merged["name"] = name
        per_program.append((program, profile_from_table(merged, f"{src} [programs.{program}]")))

    return InterfaceProfile(
        name=name, constants=tuple(fixed), description=str(data.get("description", "")), space=space, bindings=tuple(bindings),
        max_lights=lights, fixed_lights=bool(data.get("fixed_lights", False)), assume=tuple(assumed),
        builtin_state=builtin, glsl_es=bool(data.get("glsl_es", False)), source=src, prelude=prelude,
        programs=tuple(per_program), inferred=tuple(inferred), spot_falloff=falloff,
    )


def load_profile_file(path: Path) -> InterfaceProfile:
    path = Path(path)
    src = str(path)
    try:
        data = toml_cache.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        _fail(src, "-", "file not found")
    except (OSError, UnicodeDecodeError) as exc:
        _fail(src, "-", f"cannot be read: {exc}")
    except toml_cache.TOMLSyntaxError as exc:
        _fail(src, "-", f"not valid TOML: {exc}")
    if not isinstance(data.get("name"), str):  # a file's name is its own, not its file name's
        _fail(src, "name", "a profile file needs a name (name = \"my-course\"): docs/interface.md, "
                           "\"Writing a profile\"")
    profile = profile_from_table(data, src)
    _refuse_shadowing(profile, path)
    return profile


def _builtin_profiles() -> dict[str, Path]:
    """glgrade's own profiles, by name: labs/interfaces/ of the package, never a course's."""
    from .locations import builtin_root

    folder = builtin_root() / "labs" / "interfaces"
    return {p.stem: p.resolve() for p in sorted(folder.glob("*.toml"))} if folder.is_dir() else {}


def _refuse_shadowing(profile: InterfaceProfile, path: Path) -> None:
    """A file other than glgrade's own may not take a built-in profile's name: results record
    the name, and ``glgrade`` is the default interface itself (InterfaceProfile.is_default:
    a course file named so would be graded as if it were glgrade's names)."""
    builtin = _builtin_profiles().get(profile.name)
    if builtin is None or builtin == path.resolve():
        return
    # A copy of the built-in file (its comments or description edited) is that profile, as
    # a batch folder's provenance counts it (classroom/provenance.py); anything else is not.
    own = load_profile_file(builtin)
    if replace(profile, description="", source="") != replace(own, description="", source=""):
        _fail(str(path), "name", _shadowing(profile.name))


def _shadowing(name: str) -> str:
    what = "glgrade's own interface, the default" if name == DEFAULT_PROFILE else "one of glgrade's built-in profiles"
    return (f"{name!r} is the name of {what} (labs/interfaces/{name}.toml), and this profile maps other names or "
            "values: give it a name of its own")


def load_profile(ref: Optional[str] = None, base: Optional[Path] = None) -> InterfaceProfile:
    """A profile by built-in name (labs/interfaces/NAME.toml) or by file path (relative to ``base``)."""
    ref = ref or DEFAULT_PROFILE
    as_path = Path(ref)
    if base is not None and not as_path.is_absolute():
        as_path = Path(base) / as_path
    if ref.endswith(".toml") or as_path.is_file():
        return load_profile_file(as_path)
    named = _named_profiles()
    if ref in named:
        return load_profile_file(named[ref])
    known = sorted(named)
    close = difflib.get_close_matches(ref, known, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise ProfileError(None, ref, f"no such interface profile (built-in: {', '.join(known) or 'none'}){hint}")


def lab_profile(table, src: str, lab_root: Path, programs=()) -> InterfaceProfile:
    """A lab's ``[interface]``: ``profile = NAME|FILE`` or an inline profile table.

    ``declared_in = FOLDER`` names shaders of the lab (its starter, a model
    solution) that declare the whole interface: the profile is checked
    against them, so a profile naming a uniform the course's shaders lack is
    rejected when the lab is loaded, not discovered in a student's grades.
    ``programs`` are the lab's (name, vertex, fragment) (or (vertex, fragment)): each is
    checked against the profile its shaders read (a profile's ``[programs.NAME]``), its
    prelude's declarations counted.
    """
    if isinstance(table, str):
        table = {"profile": table}
    if not isinstance(table, dict):
        _fail(src, "interface", "must be a table or a profile name")
    table = dict(table)
    declared_in = table.pop("declared_in", None)
    if "profile" in table:
        extra = sorted(set(table) - {"profile"})
        if extra:
            _fail(src, f"interface.{extra[0]}", "give either profile = NAME|FILE or an inline profile, not both")
        ref = table["profile"]
        if not isinstance(ref, str):
            _fail(src, "interface.profile", f"must be a profile name or file, got {ref!r}")
        profile = load_profile(ref, base=lab_root)
    else:
        profile = profile_from_table(table, f"{src} [interface]", default_name=lab_root.name)
        if profile.name in _builtin_profiles():
            _fail(f"{src} [interface]", "name", _shadowing(profile.name))
    if declared_in is not None:
        if not isinstance(declared_in, str):
            _fail(src, "interface.declared_in", f"must be a folder of the lab, got {declared_in!r}")
        from .glsl_declarations import read_declarations_after

        folder = (lab_root / declared_in).resolve()
        if not folder.is_dir() or lab_root.resolve() not in folder.parents:
            _fail(src, "interface.declared_in", f"{declared_in!r} is not a folder inside the lab")
        for item in programs:
            program, vertex, fragment = item if len(item) == 3 else (None, *item)
            own = profile.for_program(program)
            texts = []
            for name, stage, prelude in ((vertex, "vertex", own.prelude[0]), (fragment, "fragment", own.prelude[1])):
                if not (folder / name).is_file():
                    _fail(src, "interface.declared_in", f"{declared_in}/{name} does not exist")
                texts.append(read_declarations_after(prelude, (folder / name).read_text(encoding="utf-8", errors="replace"),
                                                     name, stage))
            merged = texts[0].merged(texts[1])
            declared = {d.name: d.type for d in merged.items if d.storage in ("uniform", "attribute")}
            check_declared(own, declared, f"{declared_in}/{vertex} + {fragment}")
    return profile


def check_declared(profile: InterfaceProfile, declared: Mapping[str, str], program: str) -> None:
    """Reject a profile naming a uniform or attribute that ``declared`` (name -> GLSL type) lacks.

    ``declared`` is what a program that writes the whole interface (the lab's
    ``declared_in`` shaders) declares, light arrays expanded to ``[0]``.
    Built-in state is always declared.
    """
    src = profile.source or profile.name
    for b in profile.bindings:
        if b.builtin:
            continue
        name = b.glsl_name(0)
        if name not in declared:
            _fail(src, b.quantity, f"names {b.name!r}, which {program} does not declare")
        if declared[name] != b.type and not (b.quantity == "attribute.position" and declared[name] in ("vec3", "vec4")):
            _fail(src, b.quantity, f"{b.name!r} is declared as {declared[name]} in {program}, the profile says {b.type}")


def with_interface(lab, ref: Optional[str]):
    """``lab`` with ``--interface NAME|FILE`` in place of its own profile (``ref`` None: unchanged)."""
    if not ref:
        return lab
    from .lab_kinds import KINDS, interface_kinds

    if not KINDS[lab.kind].interface:
        raise ProfileError(None, "--interface",
                           f"lab {lab.id} is a {lab.kind} lab; only {interface_kinds()} labs have an interface")
    path = Path(ref)
    stable = str(path.resolve()) if path.is_file() else ref  # the worker may run elsewhere: a full path
    return lab.with_interface(load_profile(stable), stable)
