"""The sentences about a course's conventions that fit_scene, adapt_scene and ``glgrade
interface`` say: a spot's fall-off model and a material with one colour for ambient and
diffuse.  Kept in one place, each a template of named fields with its Czech translation in
the catalogue; a note of fit_scene that a student reads is said through it (``say``), the
others are formatted in English as the rest of fit_scene's sentences still are."""
from __future__ import annotations


def N_(message: str) -> str:
    """Marks a template for Babel's extraction (babel.cfg), as report/i18n.py's N_ does; the
    model may not import the reports, so the marker is this module's own."""
    return message


# fit_scene: a check skipped
EVERY_LIGHT_A_SOFT_SPOT = N_("light {i} of scene {scene!r} is a {kind} light; interface {profile!r} draws every "
                              "light as a spot fading between two cones, and a light that is no spot has both at 180 "
                              "degrees, where that fade divides by zero")
TWO_MATERIAL_COLOURS = N_("object {object!r} of scene {scene!r} has an ambient colour that is not its diffuse colour; "
                           "interface {profile!r} gives its materials one colour for both")
AMBIENT_NOT_ALONE = N_("this check grades the ambient term alone; interface {profile!r} gives its materials one colour "
                        "for ambient and diffuse and {why}, so its diffuse term cannot be turned off beside the "
                        "ambient")
AMBIENT_IS_A_FRACTION = N_("its ambient is a fraction of the light's colour")
LIGHTS_HAVE_NO_COLOUR = N_("its lights have no colour of their own")
DIFFUSE_NOT_ALONE = N_("this check grades the diffuse term alone; interface {profile!r} gives its materials one colour "
                        "for ambient and diffuse and its shaders write their {what} in, so its ambient term cannot be "
                        "turned off beside the diffuse")

# fit_scene: a check drawn, and how
SPOT_FADE_DRAWN = N_("light {i}: the spot fades as interface {profile!r} says, {formula} (spot_falloff = "
                      "{falloff!r}), for reference and student alike")
SPOT_FADE_DRAWN_INNER = N_("light {i}: the spot fades as interface {profile!r} says, {formula} (spot_falloff = "
                            "{falloff!r}), from its cutoff of {cutoff:g} degrees to an inner cone of {inner:g} degrees "
                            "({whose}), for reference and student alike")
INNER_CONE_OF_SCENE = N_("the scene's")
INNER_CONE_FROM_SHARE = N_("{share:g} x the cutoff: the scene gives no inner cone")
ONE_COLOUR_AMBIENT = N_("the material colour: interface {profile!r} gives its materials one colour for ambient and "
                         "diffuse, so the ambient check is drawn with the lights' diffuse and specular colours black, "
                         "for reference and student alike")
ONE_COLOUR_DIFFUSE = N_("the material colour: interface {profile!r} gives its materials one colour for ambient and "
                         "diffuse, so the diffuse check is drawn without ambient light, for reference and student "
                         "alike")

# adapt_scene (glgrade init --profile): what changed in a scene
SPOT_AS_ITS_FIELDS = N_("light {i}: {fields} (the course's spot fades as {formula})")
SPOT_INNER_CONE = N_("light {i}: an inner cone of {inner:g} degrees ({share:g} x the cutoff; the course's spot fades "
                      "as {formula})")
AMBIENT_AS_DIFFUSE = N_("object {object!r}: ambient = diffuse (the course's materials have one colour for both)")

# glgrade interface
SAYS_ONE_COLOUR = N_("assumes material.ambient = material.diffuse (one colour for both terms: an ambient check is "
                      "drawn with the lights' diffuse and specular off, a diffuse check without ambient light)")
SAYS_FALLOFF = N_("spot fall-off {falloff}: {formula}; the reference draws the course's spots fading so, and "
                   "their checks are graded{cones}")
FALLOFF_CONES = N_(" (between a scene's cutoff and its inner cone, {share:g} x the cutoff where the scene gives none)")

# A portability note (io/glsl_portability.py): what this driver compiled and a strict one refuses
FLOAT_SUFFIX_NOTE = N_("{file}: {example}{more} on {where}: the f suffix is not valid {version} (it came in {since}), "
                        "so some drivers refuse the file as a compile error; this one accepted it and it costs nothing "
                        "here; write {portable} to be portable")
FLOAT_SUFFIX_HINT = N_("this line writes {example}: the f suffix is not valid {version} (it came in {since}), which "
                        "some drivers accept anyway; write {portable}")

