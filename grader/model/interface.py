"""Interface profiles: which names a course's shaders read the lighting equation's quantities under.

The reference shaders, the scenes and the comparison never change with a
profile.  A profile says only how each *quantity* of the equation (the
material's diffuse colour, light 2's position, the view matrix, ...) reaches
the student's program: under which GLSL name, as which type, encoded how
(a light position as a homogeneous vec4, a vec3 point or a vec3 direction; a
spot cutoff in degrees or as its cosine), in which space (eye space, as the
OpenGL equation and glgrade do, or world space with a camera-position
uniform), or through OpenGL's built-in state (``gl_LightSource[i]``,
``gl_FrontMaterial``) set with ``glLight*``/``glMaterial*``.

A quantity the profile does not map is one the course leaves out.  A scene
that needs it (an emissive material where there is no emission uniform, a
spot light where there are no spot uniforms, three lights where the course
has one) cannot be drawn for that course: ``fit_scene`` says why, and the
check is skipped with that note.  A profile may instead state what its
shaders *assume* for a quantity they never read (world-space shaders compute
the view direction from the camera, so they assume a local viewer): the
scene is then drawn with that value for the reference and the student alike,
and the note says so.

Names with ``{i}`` are per light (``lights[{i}].diffuse``: an array of
structs; ``lightDiffuse[{i}]``: parallel arrays); a light quantity without
``{i}`` makes a single-light interface.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Optional

import numpy as np

from . import course_words as words
from .message import say
from .scene import Light, Lighting, Material, Scene
from .spots import INNER_CONE_SHARE, REFERENCE_FALLOFF, SPOT_FALLOFFS, SpotFalloff, inner_cutoff  # noqa: F401 (API)

SPACES = ("eye", "world")

# quantity -> (allowed GLSL types, first one the default; what it is)
QUANTITIES: dict[str, tuple[tuple[str, ...], str]] = {
    "attribute.position": (("vec3", "vec4"), "vertex position, object space"),
    "attribute.normal": (("vec3", "vec4"), "vertex normal, object space (a vec4 is fed w = 0)"),
    "attribute.color": (("vec4", "vec3"), "a per-vertex colour the course multiplies in (fed one stated value)"),
    "attribute.texcoord": (("vec2", "vec3"), "texture coordinates (fed one stated value; the textures are white)"),
    "matrix.model": (("mat4",), "object -> world"),
    "matrix.view": (("mat4",), "world -> eye"),
    "matrix.projection": (("mat4",), "eye -> clip"),
    "matrix.model_view": (("mat4",), "object -> eye (view * model)"),
    "matrix.view_projection": (("mat4",), "world -> clip (projection * view)"),
    "matrix.model_view_projection": (("mat4",), "object -> clip"),
    "matrix.normal": (("mat3", "mat4"), "normal matrix of the lighting space"),
    "camera.position": (("vec3", "vec4"), "the eye, world space (world-space profiles)"),
    "light_model.global_ambient": (("vec4", "vec3"), "the light model's global ambient"),
    "light_model.local_viewer": (("bool", "int"), "local (true) or infinite viewer"),
    "light_model.light_count": (("int",), "how many lights are on"),
    "light.ambient": (("vec4", "vec3"), "light ambient colour"),
    "light.diffuse": (("vec4", "vec3"), "light diffuse colour"),
    "light.specular": (("vec4", "vec3"), "light specular colour"),
    "light.color": (("vec3", "vec4"), "one colour for the light's diffuse and specular"),
    "light.position": (("vec4", "vec3"), "light position or direction"),
    "light.type": (("int",), "the light's kind as the course numbers it (directional, point, spot)"),
    "light.attenuation": (("vec3",), "(kc, kl, kq) packed in one vec3"),
    "light.spot_direction": (("vec3", "vec4"), "spot direction"),
    "light.shine_direction": (("vec3",), "the way the light shines: a directional light's direction, a spot's axis "
                                         "(one field for both, beside a point position, as typed lights keep it)"),
    "light.spot_exponent": (("float",), "spot exponent"),
    "light.spot_cutoff": (("float",), "spot cutoff"),
    "light.spot_inner_cutoff": (("float",), "the inner cone of a spot whose fall-off fades between two cones "
                                            "(spot_falloff); fed the cutoff where a light is no spot"),
    "light.constant_attenuation": (("float",), "kc"),
    "light.linear_attenuation": (("float",), "kl"),
    "light.quadratic_attenuation": (("float",), "kq"),
    "light.ambient_product": (("vec4", "vec3"), "material ambient * light ambient, per channel"),
    "light.diffuse_product": (("vec4", "vec3"), "material diffuse * light diffuse, per channel"),
    "light.specular_product": (("vec4", "vec3"), "material specular * light specular, per channel"),
    "material.ambient": (("vec4", "vec3"), "material ambient colour"),
    "material.diffuse": (("vec4", "vec3"), "material diffuse colour (its alpha is the output alpha)"),
    "material.specular": (("vec4", "vec3"), "material specular colour"),
    "material.emission": (("vec4", "vec3"), "material emission"),
    "material.shininess": (("float",), "shininess exponent"),
    "material.texture": (("sampler2D",), "a texture multiplied into the material (bound to a 1x1 white texture)"),
}

# How a light position may be encoded: homogeneous vec4 (OpenGL), a vec3 point
# (point and spot lights only), a vec3 pointing towards the light or the way
# the light shines (directional lights only, as LearnOpenGL's DirLight).
# "typed" (a vec3 with light.type mapped): a point for point and spot lights, the direction
# towards the light for directional ones, the light's type saying which.  A vec4 may be a
# "point" too: a course that always reads xyz as a point (w ignored by design) is given
# point lights only, w = 1.
POSITION_ENCODINGS = ("homogeneous", "point", "towards", "from", "typed")
CUTOFF_ENCODINGS = ("degrees", "cosine", "radians")
LIGHT_KINDS = ("directional", "point", "spot")
ENCODINGS = {"light.position": POSITION_ENCODINGS, "light.spot_cutoff": CUTOFF_ENCODINGS,
             "light.spot_inner_cutoff": CUTOFF_ENCODINGS}

# What a left-out quantity stands for when it is not read: the value at which
# the equation is the same with or without it.
NEUTRAL = {
    "light_model.global_ambient": (0.0, 0.0, 0.0),
    "material.emission": (0.0, 0.0, 0.0),
    "light_model.local_viewer": False,
}
ASSUMABLE = ("light_model.global_ambient", "light_model.local_viewer", "material.emission", "light.ambient",
             "material.ambient")
# assume.material_ambient: the course's material has one colour for its ambient and diffuse
# terms (LearnOpenGL's light.ambient * material.diffuse, or * texture(material.diffuse, uv)).
SHARED_AMBIENT = "diffuse"


def falloff_agrees(falloff: SpotFalloff, light: Light) -> bool:
    """Whether ``light`` (a spot) is drawn fading as ``falloff`` does: it is given that fade, or
    it is OpenGL's spot on fields where the two draw the same."""
    if light.spot_falloff == falloff.name:
        return True
    if falloff.agrees_when is None or light.spot_falloff != REFERENCE_FALLOFF:
        return False
    return all(float(getattr(light, field)) == value for field, value in falloff.agrees_when)


def course_spot(falloff: SpotFalloff, light: Light) -> Light:
    """``light`` (a spot) drawn fading as ``falloff`` does, for reference and student alike: a
    fade between two cones gets the scene's inner cone, else INNER_CONE_SHARE of the cutoff."""
    inner = None
    if falloff.inner_cone:
        inner = light.spot_inner_cutoff
        if inner is None:
            inner = INNER_CONE_SHARE * float(light.spot_cutoff)
    return replace(light, spot_falloff=falloff.name, spot_inner_cutoff=inner)


ATTENUATION = ("light.constant_attenuation", "light.linear_attenuation", "light.quadratic_attenuation")
# What an attribute the course reads beyond position and normal is fed when the profile states no value.
ATTRIBUTE_DEFAULTS = {"attribute.color": (1.0, 1.0, 1.0, 1.0), "attribute.texcoord": (0.0, 0.0, 0.0)}
PRODUCTS = {"light.ambient_product": ("ambient", "ambient"), "light.diffuse_product": ("diffuse", "diffuse"),
            "light.specular_product": ("specular", "specular")}

# OpenGL's built-in state, the names GLSL 1.10/1.20 shaders read it by.
BUILTIN_NAMES = {
    "attribute.position": ("gl_Vertex", "vec4"),
    "attribute.normal": ("gl_Normal", "vec3"),
    "matrix.model_view": ("gl_ModelViewMatrix", "mat4"),
    "matrix.projection": ("gl_ProjectionMatrix", "mat4"),
    "matrix.model_view_projection": ("gl_ModelViewProjectionMatrix", "mat4"),
    "matrix.normal": ("gl_NormalMatrix", "mat3"),
    "light_model.global_ambient": ("gl_LightModel.ambient", "vec4"),
    "light.ambient": ("gl_LightSource[{i}].ambient", "vec4"),
    "light.diffuse": ("gl_LightSource[{i}].diffuse", "vec4"),
    "light.specular": ("gl_LightSource[{i}].specular", "vec4"),
    "light.position": ("gl_LightSource[{i}].position", "vec4"),
    "light.spot_direction": ("gl_LightSource[{i}].spotDirection", "vec3"),
    "light.spot_exponent": ("gl_LightSource[{i}].spotExponent", "float"),
    "light.spot_cutoff": ("gl_LightSource[{i}].spotCutoff", "float"),
    "light.constant_attenuation": ("gl_LightSource[{i}].constantAttenuation", "float"),
    "light.linear_attenuation": ("gl_LightSource[{i}].linearAttenuation", "float"),
    "light.quadratic_attenuation": ("gl_LightSource[{i}].quadraticAttenuation", "float"),
    "light.ambient_product": ("gl_FrontLightProduct[{i}].ambient", "vec4"),
    "light.diffuse_product": ("gl_FrontLightProduct[{i}].diffuse", "vec4"),
    "light.specular_product": ("gl_FrontLightProduct[{i}].specular", "vec4"),
    "material.ambient": ("gl_FrontMaterial.ambient", "vec4"),
    "material.diffuse": ("gl_FrontMaterial.diffuse", "vec4"),
    "material.specular": ("gl_FrontMaterial.specular", "vec4"),
    "material.emission": ("gl_FrontMaterial.emission", "vec4"),
    "material.shininess": ("gl_FrontMaterial.shininess", "float"),
}
BUILTIN_MAX_LIGHTS = 8  # GL_MAX_LIGHTS is at least 8, and Mesa's is 8
BUILTIN_MAX_EXPONENT = 128.0  # GL_MAX_SHININESS / GL_MAX_SPOT_EXPONENT


@dataclass(frozen=True)
class Binding:
    """One quantity and the GLSL name (``{i}``: the light's index) it is uploaded under."""

    quantity: str
    name: str
    type: str
    encoding: Optional[str] = None  # light.position / light.spot_cutoff only
    # light.type: (kind, the course's number) per light kind the course has
    values: tuple[tuple[str, int], ...] = ()
    # attribute.color / attribute.texcoord: the one value every vertex is fed
    value: Optional[tuple[float, ...]] = None

    @property
    def per_light(self) -> bool:
        return self.quantity.startswith("light.")

    def glsl_name(self, index: int = 0) -> str:
        return self.name.replace("{i}", str(index))

    @property
    def builtin(self) -> bool:
        return self.name.startswith("gl_")


@dataclass(frozen=True)
class InterfaceProfile:
    name: str
    description: str
    space: str  # "eye" or "world"
    bindings: tuple[Binding, ...]
    max_lights: int  # room for this many lights (1 without {i})
    fixed_lights: bool = False  # the shader always sums max_lights lights (unused ones are uploaded black)
    assume: tuple[tuple[str, object], ...] = ()  # (quantity, value) the shaders hard-code
    constants: tuple[tuple[str, object], ...] = ()  # (uniform, value) set on every draw (a course's switches)
    builtin_state: bool = False  # OpenGL built-in state (compatibility profile, GLSL 1.10/1.20)
    glsl_es: bool = False  # GLSL ES 1.00 / 3.00 sources (WebGL) are accepted
    source: Optional[str] = None  # the file it came from, or "built-in"
    # What the course's application puts before each stage's source (#version, #defines, the
    # uniforms it declares itself), (vertex, fragment): the student's files start without it,
    # and the compiler gets prelude + file.
    prelude: tuple[str, str] = ("", "")
    # program name -> the profile its shaders read, for a lab whose programs name things apart
    # (a shading-modes course's flat, Gouraud and Phong shaders); the others read this one.
    programs: tuple[tuple[str, "InterfaceProfile"], ...] = ()
    inferred: tuple[str, ...] = ()  # quantities of ``assume`` the loader inferred (the profile did not say)
    spot_falloff: str = REFERENCE_FALLOFF  # a name of SPOT_FALLOFFS: how the course's spot fades

    @property
    def falloff(self) -> SpotFalloff:
        return SPOT_FALLOFFS[self.spot_falloff]

    @property
    def shares_ambient(self) -> bool:
        """The course's material has one colour for ambient and diffuse (assume.material_ambient)."""
        return (bool(self.assume) and self.assumed.get("material.ambient") == SHARED_AMBIENT
                and self.binding("material.ambient") is None)

    def for_program(self, program: Optional[str]) -> "InterfaceProfile":
        """The profile ``program``'s shaders read."""
        for name, profile in self.programs:
            if name == program:
                return profile
        return self

    def binding(self, quantity: str) -> Optional[Binding]:
        for b in self.bindings:
            if b.quantity == quantity:
                return b
        return None

    def has(self, *quantities: str) -> bool:
        return all(self.binding(q) is not None for q in quantities)

    @property
    def assumed(self) -> dict:
        return dict(self.assume)

    @property
    def left_out(self) -> tuple[str, ...]:
        """Quantities nobody provides: neither bound nor assumed nor derivable."""
        derivable = _derivable(self)
        return tuple(q for q in QUANTITIES if q not in derivable and q not in self.assumed)

    @property
    def is_default(self) -> bool:
        return self.name == "glgrade"

    def binds_uniform(self, name: str) -> bool:
        """Whether ``name`` (a program's active uniform, ``lights[3].diffuse``) is one this profile
        uploads: a bound quantity's name (any light index for ``{i}``) or a constant."""
        return self._uniform_pattern.match(name) is not None

    @cached_property
    def _uniform_pattern(self) -> "re.Pattern":
        # Made once per profile, not per question: every draw of every check asks for each of
        # its program's uniforms (escaping the names took a tenth of a failing grade's Python).
        # cached_property writes the instance's __dict__, not a field: the profile stays frozen
        # and compares and hashes as before.
        return _uniform_names(self)


def _uniform_names(profile: InterfaceProfile) -> "re.Pattern":
    """The uniforms ``profile`` uploads, as one pattern (attributes and built-in state are not uniforms)."""
    names = [re.escape(b.name).replace(re.escape("{i}"), r"\d+") for b in profile.bindings
             if not b.quantity.startswith("attribute.") and not b.builtin]
    names += [re.escape(str(name)) for name, _ in profile.constants]
    return re.compile("^(?:" + "|".join(names) + ")$") if names else re.compile(r"(?!)")


def _derivable(profile: InterfaceProfile) -> set[str]:
    """Quantities the student's program receives, directly or through a product/combined matrix."""
    have = {b.quantity for b in profile.bindings}
    if "light.color" in have:
        have |= {"light.diffuse", "light.specular"}
    if "light.attenuation" in have:
        have |= set(ATTENUATION)
    if "light.shine_direction" in have:
        have.add("light.spot_direction")
    for product, (m, _) in PRODUCTS.items():
        if product in have:
            have |= {f"material.{m}", f"light.{m}"}
    return have


# -- fitting a scene to a profile ----------------------------------------------
@dataclass(frozen=True)
class SceneFit:
    """A scene as a course with this profile can be given it: drawn (with notes) or skipped (why)."""

    scene: Optional[Scene]
    notes: tuple[str, ...] = ()
    skip: Optional[str] = None


def _rgb_nonzero(c) -> bool:
    return any(abs(float(x)) > 0.0 for x in tuple(c)[:3])


def fit_scene(profile: InterfaceProfile, scene: Scene, term: str = "full") -> SceneFit:
    """Whether ``scene`` (already reduced to ``term``) can be drawn through ``profile``.

    A value the course's interface cannot carry skips the check, unless the
    profile assumes a value for it: then reference and student alike are
    drawn with that value, and a note says so.
    """
    if profile.is_default:
        return SceneFit(scene)
    have = _derivable(profile)
    assumed = profile.assumed
    lighting, notes = scene.lighting, []
    lights = lighting.lights

    def lacks(q: str) -> bool:
        return q not in have

    if term == "emission" and lacks("material.emission") and "material.emission" not in assumed:
        return SceneFit(None, skip=f"this check grades emission, which interface {profile.name!r} leaves out")
    if len(lights) > profile.max_lights:
        return SceneFit(None, skip=f"scene {scene.name!r} has {len(lights)} lights; interface "
                                   f"{profile.name!r} has room for {profile.max_lights}")
    position = profile.binding("light.position")
    typed = profile.binding("light.type")
    # A light ambient, a global ambient only matter where some material reflects ambient light
    # (term isolation zeroes it in the diffuse and specular checks).
    ambient_seen = any(_rgb_nonzero(o.material.ambient) for o in scene.objects)
    light_ambient = assumed.get("light.ambient") if lacks("light.ambient") else None
    faded = list(lights)  # the lights with each spot fading as the course's does
    for i, light in enumerate(lights):
        kind = light.kind
        if typed is not None and kind not in dict(typed.values):
            return SceneFit(None, skip=f"light {i} of scene {scene.name!r} is a {kind} light; interface "
                                       f"{profile.name!r} numbers only {', '.join(k for k, _ in typed.values)} lights")
        # A point position with light.type and a shine direction beside it carries a directional light too.
        directional_apart = typed is not None and profile.binding("light.shine_direction") is not None
        if position is not None and position.encoding == "point" and kind == "directional" and not directional_apart:
            return SceneFit(None, skip=f"light {i} of scene {scene.name!r} is directional; interface "
                                       f"{profile.name!r} gives lights as points only")
        if position is not None and position.encoding in ("towards", "from") and kind != "directional":
            return SceneFit(None, skip=f"light {i} of scene {scene.name!r} is a {kind} light; interface "
                                       f"{profile.name!r} gives lights as directions only")
        if kind == "spot" and any(lacks(q) for q in profile.falloff.reads):
            return SceneFit(None, skip=f"light {i} of scene {scene.name!r} is a spot light; interface "
                                       f"{profile.name!r} has no spot lights")
        if kind == "spot" and not falloff_agrees(profile.falloff, light):
            # The reference draws the course's own fade (model/spots.py), so the spot is graded as
            # the course lights it; the note says with which cones.
            faded[i] = course_spot(profile.falloff, light)
            notes.append(_fade_note(profile, i, light, faded[i]))
        if kind != "spot" and _every_light_a_soft_spot(profile):
            return SceneFit(None, skip=words.EVERY_LIGHT_A_SOFT_SPOT.format(i=i, scene=scene.name, kind=kind,
                                                                            profile=profile.name))
        attenuated = (light.constant_attenuation, light.linear_attenuation, light.quadratic_attenuation) != (1.0, 0.0, 0.0)
        if kind != "directional" and attenuated and any(lacks(q) for q in ATTENUATION):
            return SceneFit(None, skip=f"light {i} of scene {scene.name!r} is attenuated; interface "
                                       f"{profile.name!r} has no attenuation")
        shared = profile.binding("light.color")
        if shared is not None and tuple(light.diffuse[:3]) != tuple(light.specular[:3]):
            return SceneFit(None, skip=f"light {i} of scene {scene.name!r} has different diffuse and specular "
                                       f"colours; interface {profile.name!r} gives a light one colour")
        for field in ("diffuse", "specular"):
            colour = tuple(float(x) for x in getattr(light, field)[:3])
            if lacks(f"light.{field}") and colour != (1.0, 1.0, 1.0):
                return SceneFit(None, skip=f"light {i} of scene {scene.name!r} has {field} colour {list(colour)}; "
                                           f"interface {profile.name!r} has no light {field} colour (its lights are white)")
        if _rgb_nonzero(light.ambient) and lacks("light.ambient") and light_ambient is None and ambient_seen:
            return SceneFit(None, skip=f"light {i} of scene {scene.name!r} has an ambient colour; interface "
                                       f"{profile.name!r} has no light ambient")
    diffuse = profile.binding("material.diffuse") or profile.binding("light.diffuse_product")
    if diffuse is not None and diffuse.type == "vec3":
        for o in scene.objects:
            if float(o.material.diffuse[3]) != 1.0:
                return SceneFit(None, skip=f"object {o.name!r} of scene {scene.name!r} has diffuse alpha "
                                           f"{o.material.diffuse[3]:g}; interface {profile.name!r} has vec3 colours "
                                           "(alpha 1)")
    if profile.builtin_state:
        # glMaterial/glLight refuse shininess and spot exponents above 128 (GL_INVALID_VALUE).
        for o in scene.objects:
            if float(o.material.shininess) > BUILTIN_MAX_EXPONENT and profile.binding("material.shininess").builtin:
                return SceneFit(None, skip=f"object {o.name!r} of scene {scene.name!r} has shininess "
                                           f"{o.material.shininess:g}; OpenGL's built-in state holds at most 128")
        for i, light in enumerate(lights):
            if light.kind == "spot" and float(light.spot_exponent) > BUILTIN_MAX_EXPONENT:
                return SceneFit(None, skip=f"light {i} of scene {scene.name!r} has spot exponent "
                                           f"{light.spot_exponent:g}; OpenGL's built-in state holds at most 128")
    changes = {}
    if tuple(faded) != tuple(lights):
        lights = changes["lights"] = tuple(faded)
    if lacks("light_model.global_ambient") and "light_model.global_ambient" in assumed:
        # The course's shaders behave as if this were the global ambient: draw everyone with it.
        value = assumed["light_model.global_ambient"]
        value = tuple(float(x) for x in value) + (1.0,) * (4 - len(value))
        if value[:3] != tuple(lighting.global_ambient)[:3]:
            changes["global_ambient"] = value
            notes.append(f"the global ambient: interface {profile.name!r} has none, so reference and "
                         f"student are drawn with {list(value[:3])}")
    elif lacks("light_model.global_ambient") and _rgb_nonzero(lighting.global_ambient) and ambient_seen:
        return SceneFit(None, skip=f"scene {scene.name!r} has a global ambient; interface "
                                   f"{profile.name!r} leaves it out")
    if lacks("light_model.local_viewer"):
        value = bool(assumed.get("light_model.local_viewer", NEUTRAL["light_model.local_viewer"]))
        if value != lighting.local_viewer:
            changes["local_viewer"] = value
            viewer = "a local" if value else "an infinite"
            why = (" (its shaders are given the camera's position, so they see from it)"
                   if "light_model.local_viewer" in profile.inferred else "")
            notes.append(f"the viewer model: interface {profile.name!r} has no local-viewer switch, so "
                         f"reference and student are drawn with {viewer} viewer{why}")
    if light_ambient is not None:
        # The course's light ambient is a fraction of its colour (0.2 * lightColor; 0: none):
        # reference and student are drawn with that, where a material reflects it.
        fraction = float(light_ambient)
        made = tuple(replace(light, ambient=tuple(fraction * float(c) for c in light.diffuse[:3]) + (1.0,))
                     for light in lights)
        if ambient_seen and any(tuple(a.ambient[:3]) != tuple(b.ambient[:3]) for a, b in zip(made, lights)):
            changes["lights"] = made
            if fraction:
                notes.append(f"the light ambient: interface {profile.name!r} has none of its own, its lights' "
                             f"ambient is {fraction:g} x their colour, so reference and student are drawn with that")
            else:
                notes.append(f"the light ambient: interface {profile.name!r}'s lights add no ambient light, so "
                             "reference and student are drawn without it")
    if profile.shares_ambient:
        # One material colour for the ambient and diffuse terms: the student's material colour is
        # the isolated material's ambient in an ambient check (its diffuse is zeroed there) and its
        # diffuse elsewhere (material_colours).  Each check's other light is turned off, for
        # reference and student alike, so that the one colour lights only the graded term.
        made = changes.get("lights", lights)
        # Where no light is ambient, a material's ambient colour adds nothing in the reference and
        # its diffuse one is all the course's colour needs to be (unless it has none: then the
        # course would be fed the ambient colour, material_colours' rule for an ambient check).
        unlit = not (_rgb_nonzero(changes.get("global_ambient", lighting.global_ambient))
                     or any(_rgb_nonzero(l.ambient) for l in made))
        odd = next((o for o in scene.objects if tuple(o.material.ambient[:3]) != tuple(o.material.diffuse[:3])
                    and not (unlit and _rgb_nonzero(o.material.diffuse))), None)
        if term == "full" and odd is not None:
            return SceneFit(None, skip=words.TWO_MATERIAL_COLOURS.format(object=odd.name, scene=scene.name,
                                                                         profile=profile.name))
        if term == "ambient":
            if light_ambient or lacks("light.diffuse") or lacks("light.specular"):
                why = words.AMBIENT_IS_A_FRACTION if light_ambient else words.LIGHTS_HAVE_NO_COLOUR
                return SceneFit(None, skip=words.AMBIENT_NOT_ALONE.format(profile=profile.name, why=why))
            dark = tuple(replace(l, diffuse=(0.0, 0.0, 0.0, 1.0), specular=(0.0, 0.0, 0.0, 1.0)) for l in made)
            if dark != tuple(made):
                changes["lights"] = dark
                notes.append(words.ONE_COLOUR_AMBIENT.format(profile=profile.name))
        elif term == "diffuse":  # (a specular check's material has no diffuse colour to light)
            unlit = tuple(replace(l, ambient=(0.0, 0.0, 0.0, 1.0)) for l in made)
            global_ambient = changes.get("global_ambient", lighting.global_ambient)
            fixed = [what for what, on in (("light ambient", light_ambient), (
                "global ambient", lacks("light_model.global_ambient") and _rgb_nonzero(global_ambient))) if on]
            if fixed:
                return SceneFit(None, skip=words.DIFFUSE_NOT_ALONE.format(profile=profile.name, what=fixed[0]))
            if unlit != tuple(made) or _rgb_nonzero(global_ambient):
                changes["lights"] = unlit
                changes["global_ambient"] = (0.0, 0.0, 0.0, 1.0)
                notes.append(words.ONE_COLOUR_DIFFUSE.format(profile=profile.name))
    if term == "ambient":
        global_ambient = changes.get("global_ambient", lighting.global_ambient)
        light_ambients = [l.ambient for l in changes.get("lights", lights)]
        if not (_rgb_nonzero(global_ambient) or any(map(_rgb_nonzero, light_ambients))):
            return SceneFit(None, skip=f"this check grades the ambient term, and interface {profile.name!r} "
                                       f"gives scene {scene.name!r} no ambient light")
    objects = scene.objects
    if lacks("material.emission") and any(_rgb_nonzero(o.material.emission) for o in objects):
        if "material.emission" not in assumed:
            return SceneFit(None, skip=f"scene {scene.name!r} has an emissive material; interface "
                                       f"{profile.name!r} leaves emission out")
    if changes:
        scene = replace(scene, lighting=replace(lighting, **changes))
    return SceneFit(scene, tuple(notes))


def _every_light_a_soft_spot(profile: InterfaceProfile) -> bool:
    """The course fades every light between two cones (no light.type to tell a spot apart)."""
    return profile.falloff.inner_cone and profile.binding("light.type") is None and profile.has(
        *profile.falloff.reads)


def _fade_note(profile: InterfaceProfile, i: int, light: Light, faded: Light):
    """What fit_scene changed of spot ``i``: the fade it is drawn with, and its inner cone."""
    falloff = profile.falloff
    said = dict(i=i, profile=profile.name, formula=falloff.formula, falloff=falloff.name)
    if not falloff.inner_cone:
        return say(words.SPOT_FADE_DRAWN, **said)
    whose = (say(words.INNER_CONE_OF_SCENE) if light.spot_inner_cutoff is not None
             else say(words.INNER_CONE_FROM_SHARE, share=INNER_CONE_SHARE))
    return say(words.SPOT_FADE_DRAWN_INNER, **said, cutoff=float(faded.spot_cutoff),
               inner=float(faded.spot_inner_cutoff), whose=whose)


def falloff_fields(falloff: SpotFalloff, between: str) -> str:
    """The spot fields on which ``falloff`` draws as the reference: "spot_exponent 0"."""
    return " and ".join(f"{k}{between}{v:g}" for k, v in falloff.agrees_when or ())


def material_colours(profile: InterfaceProfile, material: Material) -> Material:
    """The material as the course's uniforms carry it: where its materials have one colour for
    ambient and diffuse, an ambient check's material (diffuse zeroed by term isolation) gives
    that colour its ambient; fit_scene turns the lights' other colours off so it lights only
    that term."""
    if not profile.shares_ambient or _rgb_nonzero(material.diffuse):
        return material
    return replace(material, diffuse=tuple(material.ambient[:3]) + (float(material.diffuse[3]),))


# -- values of the quantities ---------------------------------------------------
def light_values(light: Light, material: Material) -> dict[str, object]:
    """A light's quantities in the scene's eye space, OpenGL's encodings, products included."""
    out = {
        "light.ambient": light.ambient, "light.diffuse": light.diffuse, "light.specular": light.specular,
        "light.color": light.diffuse,
        "light.position": light.position, "light.spot_direction": light.spot_direction,
        "light.spot_exponent": light.spot_exponent, "light.spot_cutoff": light.spot_cutoff,
        # A spot's inner cone (fit_scene gives a course's soft spot one); a light that is no spot
        # has none, and its cutoff (180: every direction inside) stands for it.
        "light.spot_inner_cutoff": inner_cutoff(light),
        # Not a quantity of any course: the reference's number of the fade it draws (spots.py).
        "light.spot_falloff": SPOT_FALLOFFS[light.spot_falloff].number,
        "light.constant_attenuation": light.constant_attenuation,
        "light.linear_attenuation": light.linear_attenuation,
        "light.quadratic_attenuation": light.quadratic_attenuation,
        "light.type": light.kind,  # numbered by the profile's values when bound
        "light.shine_direction": (tuple(-float(x) for x in light.position[:3]) if light.kind == "directional"
                                  else tuple(light.spot_direction)),
        "light.attenuation": (light.constant_attenuation, light.linear_attenuation, light.quadratic_attenuation),
    }
    for product, (m, l) in PRODUCTS.items():
        mc, lc = getattr(material, m), getattr(light, l)
        # OpenGL's light products keep the material's alpha (as gl_FrontLightProduct does).
        out[product] = tuple(float(a) * float(b) for a, b in zip(mc[:3], lc[:3])) + (float(mc[3]),)
    return out


BLACK_LIGHT = Light()  # OpenGL's default for lights 1..7: every colour black


def lighting_lights(profile: InterfaceProfile, lighting: Lighting) -> tuple[Light, ...]:
    """The lights to upload: the scene's, padded with black ones when the shader sums a fixed number."""
    lights = tuple(lighting.lights)
    if profile.fixed_lights or profile.builtin_state:
        lights = lights + (BLACK_LIGHT,) * (profile.max_lights - len(lights))
    return lights


_VERSION = re.compile(r"^\s*#\s*version\s+(\d+)(?:\s+(es))?\s*$", re.M)


def glsl_version(text: str) -> tuple[Optional[int], bool]:
    """(version number, is ES) of a shader's ``#version`` line; (None, False) without one."""
    m = _VERSION.search(text)
    if not m:
        return None, False
    number = int(m.group(1))
    return number, bool(m.group(2)) or number == 100


def prepare_sources(texts: tuple[str, ...], profile: InterfaceProfile) -> tuple[str, ...]:
    """A program's sources as the compiler gets them: the profile's prelude first, if it has one;
    GLSL ES without ``#version`` becomes ES 1.00.

    WebGL 1 shaders carry no ``#version`` line (the browser compiles them as
    ES 1.00); a desktop compiler would read them as GLSL 1.10 and refuse the
    precision statements.  A program is ES when a stage has a precision
    statement (only the fragment stage needs one) and none has ``#version``;
    one with neither is desktop GLSL 1.10 (the same courses' desktop
    exercises) and stays as it is.  ``#line 1`` keeps the compiler's line
    numbers the student's own.
    """
    if any(profile.prelude):
        # What the course's application prepends (#version, its #defines): the files are written
        # to follow it, so the compiler gets it first; #line 1 keeps the files' own line numbers.
        return tuple((pre + "#line 1\n" + t) if pre else t for pre, t in zip(profile.prelude, texts))
    if not profile.glsl_es or any(glsl_version(t)[0] is not None for t in texts):
        return tuple(texts)
    if not any(_PRECISION.search(t) for t in texts):
        return tuple(texts)
    return tuple(ES_PREFIX + t for t in texts)


# What prepare_sources puts before a WebGL source: its version, and its own lines numbered from 1.
ES_PREFIX = "#version 100\n#line 1\n"


# A precision statement marks a source without #version as GLSL ES (desktop GLSL 1.10 has none).
_PRECISION = re.compile(r"^\s*precision\s+(highp|mediump|lowp)\s+float\s*;", re.M)


# glgrade's own names, as sentences written for its interface use them.
_GLGRADE_WORDS = re.compile(r"\b(VMmatrix|Pmatrix|Nmatrix|numLights|localViewer|globalAmbient"
                            r"|lights\[(?:i|\d+)\]\.[A-Za-z]+|material\.[A-Za-z]+)\b")


def translate_names(text: str, glgrade: InterfaceProfile, profile: InterfaceProfile) -> Optional[str]:
    """``text`` (written with glgrade's names) with the names ``profile``'s students know.

    None when the text names a quantity the profile does not have: such a
    sentence would not be true for this course (a mistake about localViewer
    means nothing where there is no localViewer).
    """
    if profile.is_default:
        return text
    by_name = {}
    for b in glgrade.bindings:
        by_name[b.name.replace("[{i}]", "[i]")] = b.quantity
    missing = False

    def swap(m):
        nonlocal missing
        word = m.group(1)
        index = re.search(r"\[(i|\d+)\]", word)
        quantity = by_name.get(re.sub(r"\[(?:i|\d+)\]", "[i]", word))
        target = profile.binding(quantity) if quantity else None
        if target is None:
            missing = True
            return word
        return target.name.replace("{i}", index.group(1) if index else "i")

    out = _GLGRADE_WORDS.sub(swap, text)
    return None if missing else out


def transform_hint(profile: InterfaceProfile) -> str:
    """The vertex transform a student of ``profile`` writes, for a coverage mismatch."""
    if profile.builtin_state:
        return "check the vertex transform: gl_Position = ftransform() (or gl_ModelViewProjectionMatrix * gl_Vertex)"
    name = lambda q: profile.binding(q).name  # noqa: E731
    position = profile.binding("attribute.position")
    vertex = (position.name if position.type == "vec4" else f"vec4({position.name}, 1.0)") if position else "the vertex"
    if profile.has("matrix.model_view_projection"):
        chain = name("matrix.model_view_projection")
    elif profile.has("matrix.projection", "matrix.model_view"):
        chain = f"{name('matrix.projection')} * {name('matrix.model_view')}"
    elif profile.has("matrix.projection", "matrix.view", "matrix.model"):
        chain = f"{name('matrix.projection')} * {name('matrix.view')} * {name('matrix.model')}"
    elif profile.has("matrix.view_projection", "matrix.model"):
        chain = f"{name('matrix.view_projection')} * {name('matrix.model')}"
    else:
        return "check the vertex transform (object space to clip space)"
    return f"check the vertex transform: gl_Position = {chain} * {vertex}"


# -- adapting a scene to what a profile can carry -------------------------------
def adapt_scene(profile: InterfaceProfile, scene: Scene, eye_target=None) -> tuple[Scene, tuple[str, ...]]:
    """The nearest scene a course of ``profile`` can be given, and what was changed (one
    sentence each; none: ``scene`` fits already).

    For ``glgrade init --profile``: a course with one point light and no attenuation
    (the usual first lighting exercise) meets scenes with directional lights, two lights,
    attenuation and emission, which ``fit_scene`` rightly skips.  The adapted scene keeps
    the camera, the objects and the check's point, and makes each light one the course
    has: lights past the profile's room dropped; a directional light where positions are
    points becomes a point light far out in its direction (``eye_target``, the eye-space
    point the camera looks at, is what "far out" is measured from); a point or spot light
    where lights are directions becomes a directional light towards it; a spot light
    without spot quantities a point light; attenuation removed where there is none; light
    colours white, or the specular the diffuse, where the profile has no colour or one;
    ambient colours, the global ambient and emission the course leaves out set to what it
    assumes or to nothing; alpha 1 for vec3 colours.  The reference is drawn on the same
    adapted scene, so a check stays a fair comparison of the same term.
    """
    if profile.is_default:
        return scene, ()
    have = _derivable(profile)
    assumed = profile.assumed
    changes: list[str] = []
    target = np.asarray(eye_target if eye_target is not None else (0.0, 0.0, 0.0), dtype=np.float64)
    lights = list(scene.lighting.lights)
    if len(lights) > profile.max_lights:
        dropped = (f"light {profile.max_lights}" if len(lights) == profile.max_lights + 1
                   else f"lights {profile.max_lights}-{len(lights) - 1}")
        changes.append(f"{dropped} dropped (the course has room for {profile.max_lights})")
        lights = lights[:profile.max_lights]
    position = profile.binding("light.position")
    typed = profile.binding("light.type")
    numbered = dict(typed.values) if typed is not None else None
    apart = typed is not None and profile.binding("light.shine_direction") is not None
    points_only = position is not None and position.encoding == "point" and not apart
    directions_only = position is not None and position.encoding in ("towards", "from")
    out = []
    for i, light in enumerate(lights):
        kind = light.kind
        if kind == "spot" and (any(q not in have for q in profile.falloff.reads) or (numbered is not None and "spot" not in numbered)):
            light = replace(light, spot_cutoff=180.0, spot_exponent=0.0)
            changes.append(f"light {i}: a point light at the spot's place (no spot lights)")
            kind = "point"
        if kind == "spot" and not falloff_agrees(profile.falloff, light):
            if profile.falloff.agrees_when:  # a spot whose fields make the course's fade the reference's
                light = replace(light, **dict(profile.falloff.agrees_when))
                changes.append(words.SPOT_AS_ITS_FIELDS.format(
                    i=i, fields=falloff_fields(profile.falloff, " ").replace("_", " "), formula=profile.falloff.formula))
            elif profile.falloff.inner_cone and light.spot_inner_cutoff is None:
                # Written into the course's scene, where its teacher sees (and may change) the cone
                # that grading fades it from (fit_scene).
                light = replace(light, spot_inner_cutoff=INNER_CONE_SHARE * float(light.spot_cutoff))
                changes.append(words.SPOT_INNER_CONE.format(i=i, inner=light.spot_inner_cutoff,
                                                            share=INNER_CONE_SHARE, formula=profile.falloff.formula))
        if kind == "directional" and (points_only or (numbered is not None and "directional" not in numbered)):
            d = np.asarray(light.position[:3], dtype=np.float64)
            d = d / max(float(np.linalg.norm(d)), 1e-12)
            far = 8.0 * max(float(np.linalg.norm(target)), 1.0)
            p = target + far * d
            light = replace(light, position=(float(p[0]), float(p[1]), float(p[2]), 1.0))
            changes.append(f"light {i}: a point light {far:.3g} units out in the directional light's direction "
                           "(the course's lights are points)")
            kind = "point"
        if kind != "directional" and (directions_only or (numbered is not None and kind not in numbered)):
            d = np.asarray(light.position[:3], dtype=np.float64) / float(light.position[3]) - target
            light = replace(light, position=(float(d[0]), float(d[1]), float(d[2]), 0.0), spot_cutoff=180.0)
            changes.append(f"light {i}: a directional light towards where the {kind} light was (the course's lights "
                           "are directions)")
            kind = "directional"
        attenuation = (light.constant_attenuation, light.linear_attenuation, light.quadratic_attenuation)
        if attenuation != (1.0, 0.0, 0.0) and any(q not in have for q in ATTENUATION):
            light = replace(light, constant_attenuation=1.0, linear_attenuation=0.0, quadratic_attenuation=0.0)
            if kind != "directional":
                changes.append(f"light {i}: no attenuation (the course has none)")
        for field_ in ("diffuse", "specular"):
            if f"light.{field_}" not in have and tuple(getattr(light, field_)[:3]) != (1.0, 1.0, 1.0):
                light = replace(light, **{field_: (1.0, 1.0, 1.0, 1.0)})
                changes.append(f"light {i}: {field_} white (the course's lights are white)")
        if profile.binding("light.color") is not None and tuple(light.specular[:3]) != tuple(light.diffuse[:3]):
            light = replace(light, specular=tuple(light.diffuse))
            changes.append(f"light {i}: specular = diffuse (the course gives a light one colour)")
        if "light.ambient" not in have and _rgb_nonzero(light.ambient):
            fraction = assumed.get("light.ambient")
            made = (0.0, 0.0, 0.0, 1.0) if fraction is None else tuple(
                float(fraction) * float(c) for c in light.diffuse[:3]) + (1.0,)
            if tuple(made[:3]) != tuple(light.ambient[:3]):
                light = replace(light, ambient=made)
                changes.append(f"light {i}: ambient {list(made[:3])} (the course's lights have "
                               + ("no ambient colour)" if fraction is None else f"{fraction:g} x their colour)"))
        if profile.builtin_state and kind == "spot" and float(light.spot_exponent) > BUILTIN_MAX_EXPONENT:
            light = replace(light, spot_exponent=BUILTIN_MAX_EXPONENT)
            changes.append(f"light {i}: spot exponent 128 (OpenGL's built-in state holds at most 128)")
        out.append(light)
    lighting = replace(scene.lighting, lights=tuple(out))
    if "light_model.global_ambient" not in have:
        value = assumed.get("light_model.global_ambient", NEUTRAL["light_model.global_ambient"])
        value = tuple(float(x) for x in value)[:3]
        if value != tuple(float(x) for x in lighting.global_ambient[:3]):
            lighting = replace(lighting, global_ambient=value + (1.0,))
            changes.append(f"global ambient {list(value)} (" + ("the course has none)" if not any(value)
                                                                 else "what the course's shaders add)"))
    if "light_model.local_viewer" not in have:
        value = bool(assumed.get("light_model.local_viewer", NEUTRAL["light_model.local_viewer"]))
        if value != lighting.local_viewer:
            lighting = replace(lighting, local_viewer=value)
            why = ("the course's shaders see from the camera's position" if "light_model.local_viewer" in profile.inferred
                   else "as the course's shaders assume")
            changes.append(f"{'a local' if value else 'an infinite'} viewer ({why})")
    objects = []
    vec3_colours = any(b is not None and b.type == "vec3" for b in (
        profile.binding("material.diffuse"), profile.binding("light.diffuse_product")))
    for o in scene.objects:
        m = o.material
        if "material.emission" not in have and _rgb_nonzero(m.emission):
            value = assumed.get("material.emission", (0.0, 0.0, 0.0))
            m = replace(m, emission=tuple(float(x) for x in value)[:3] + (1.0,))
            changes.append(f"object {o.name!r}: emission {list(m.emission[:3])} (the course has none)")
        if profile.shares_ambient and tuple(m.ambient[:3]) != tuple(m.diffuse[:3]):
            m = replace(m, ambient=tuple(m.diffuse[:3]) + (float(m.ambient[3]),))
            changes.append(words.AMBIENT_AS_DIFFUSE.format(object=o.name))
        if vec3_colours and float(m.diffuse[3]) != 1.0:
            m = replace(m, diffuse=tuple(m.diffuse[:3]) + (1.0,))
            changes.append(f"object {o.name!r}: opaque (the course's colours are vec3)")
        if profile.builtin_state and float(m.shininess) > BUILTIN_MAX_EXPONENT:
            m = replace(m, shininess=BUILTIN_MAX_EXPONENT)
            changes.append(f"object {o.name!r}: shininess 128 (OpenGL's built-in state holds at most 128)")
        objects.append(replace(o, material=m))
    if not changes:
        return scene, ()
    return replace(scene, lighting=lighting, objects=tuple(objects)), tuple(changes)
