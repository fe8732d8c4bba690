"""A class of independently written lighting-terms solutions, and planted near-copies of some.

Independent: each student's phong.frag is put together from their own choice, part by
part, of the ways this course's students write the lighting equation (the light vector
and attenuation, the spotlight, diffuse, specular, the sum and the clamp, a helper
function or one main), with names, declaration order, temporaries and comments of their
own, seeded per student.  Two of them share what the lecture shows and, by chance, a part
or two written the same way; never most of a shader.

Near-copies: another student's files with every name of their own renamed, the helper
functions reordered, the comments rewritten and the layout changed: what the detector
must see through.
"""
from __future__ import annotations

import random
import re

VERTEX = """#version 330 core
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
out vec3 {pos};
out vec3 {nrm};

void main()
{{
    vec4 eye = VMmatrix * vec4(position, 1.0);
    {pos} = eye.xyz;
    {nrm} = Nmatrix * normal;
    gl_Position = Pmatrix * eye;
}}
"""

DECLARATIONS = """struct Light {
    vec4 ambient, diffuse, specular, position;
    vec3 spotDirection;
    float spotExponent, spotCutoff;
    float constantAttenuation, linearAttenuation, quadraticAttenuation;
};
struct Material {
    vec4 ambient, diffuse, specular, emission;
    float shininess;
};
uniform Light lights[8];
uniform int numLights;
uniform Material material;
uniform vec4 globalAmbient;
uniform bool localViewer;
"""

WORDS = ["n", "N", "nrm", "normalDir", "unitN", "l", "L", "toLight", "lightDir", "ldir", "v", "V", "view",
         "toEye", "eyeDir", "h", "H", "halfway", "halfVec", "hv", "d", "dist", "distance_", "len", "r",
         "att", "attenuation", "fall", "k", "atten", "s", "spot", "cone", "spotF", "sp", "c", "colour", "sum",
         "acc", "result", "total", "lit", "diff", "lambert", "ndl", "nl", "spec", "blinn", "nh", "ndh", "phong",
         "amb", "ambientPart", "a", "term", "contrib", "li", "lt", "cur", "light", "i", "j", "idx", "p", "P",
         "pos", "eyePos", "fragPos", "vPos", "vNormal", "eyeN", "outColour", "fragColour", "col", "shade",
         "lightTerm", "onePoint", "illuminate", "computeLight", "spotFactor", "attFactor", "lightVector"]


def _names(rng: random.Random, keys: list[str]) -> dict[str, str]:
    chosen = rng.sample(WORDS, len(keys))
    return dict(zip(keys, chosen))


def _light_vector(rng, x) -> str:
    """The light vector and the attenuation, in one of the ways students write them."""
    choice = rng.randrange(4)
    if choice == 0:
        return (f"    vec3 {x['L']};\n    float {x['att']} = 1.0;\n"
                f"    if ({x['li']}.position.w == 0.0) {{\n        {x['L']} = normalize({x['li']}.position.xyz);\n"
                f"    }} else {{\n        vec3 {x['d']} = {x['li']}.position.xyz / {x['li']}.position.w - {x['P']};\n"
                f"        float {x['dist']} = length({x['d']});\n        {x['L']} = {x['d']} / {x['dist']};\n"
                f"        {x['att']} = 1.0 / ({x['li']}.constantAttenuation + {x['li']}.linearAttenuation * {x['dist']}"
                f" + {x['li']}.quadraticAttenuation * {x['dist']} * {x['dist']});\n    }}\n")
    if choice == 1:
        return (f"    bool {x['d']} = {x['li']}.position.w != 0.0;\n"
                f"    vec3 {x['L']} = {x['d']} ? {x['li']}.position.xyz / {x['li']}.position.w - {x['P']} : "
                f"{x['li']}.position.xyz;\n"
                f"    float {x['dist']} = {x['d']} ? length({x['L']}) : 0.0;\n"
                f"    {x['L']} = normalize({x['L']});\n"
                f"    float {x['att']} = {x['d']} ? 1.0 / ({x['li']}.constantAttenuation + {x['dist']} * "
                f"({x['li']}.linearAttenuation + {x['dist']} * {x['li']}.quadraticAttenuation)) : 1.0;\n")
    if choice == 2:
        return (f"    vec3 {x['L']} = {x['li']}.position.xyz - {x['P']} * {x['li']}.position.w;\n"
                f"    float {x['dist']} = length({x['L']});\n    {x['L']} /= {x['dist']};\n"
                f"    float {x['att']} = {x['li']}.position.w == 0.0 ? 1.0 : 1.0 / dot(vec3({x['li']}.constantAttenuation, "
                f"{x['li']}.linearAttenuation, {x['li']}.quadraticAttenuation), vec3(1.0, {x['dist']}, "
                f"{x['dist']} * {x['dist']}));\n")
    return (f"    float {x['att']};\n    vec3 {x['L']};\n    if ({x['li']}.position.w != 0.0)\n    {{\n"
            f"        {x['L']} = {x['li']}.position.xyz / {x['li']}.position.w;\n        {x['L']} -= {x['P']};\n"
            f"        float {x['dist']} = sqrt(dot({x['L']}, {x['L']}));\n        {x['L']} = normalize({x['L']});\n"
            f"        float {x['d']} = {x['li']}.quadraticAttenuation * {x['dist']};\n"
            f"        {x['d']} = ({x['d']} + {x['li']}.linearAttenuation) * {x['dist']};\n"
            f"        {x['att']} = 1.0 / ({x['d']} + {x['li']}.constantAttenuation);\n    }}\n"
            f"    else\n    {{\n        {x['att']} = 1.0;\n        {x['L']} = normalize({x['li']}.position.xyz);\n    }}\n")


def _spot(rng, x) -> str:
    choice = rng.randrange(4)
    if choice == 0:
        return (f"    float {x['s']} = 1.0;\n    if ({x['li']}.spotCutoff != 180.0) {{\n"
                f"        float {x['c']} = dot(-{x['L']}, normalize({x['li']}.spotDirection));\n"
                f"        {x['s']} = {x['c']} < cos(radians({x['li']}.spotCutoff)) ? 0.0 : "
                f"pow(max({x['c']}, 0.0), {x['li']}.spotExponent);\n    }}\n")
    if choice == 1:
        return (f"    float {x['s']} = 1.0;\n    if ({x['li']}.spotCutoff < 180.0)\n    {{\n"
                f"        float {x['c']} = max(dot(normalize({x['li']}.spotDirection), -{x['L']}), 0.0);\n"
                f"        if ({x['c']} >= cos(radians({x['li']}.spotCutoff)))\n"
                f"            {x['s']} = pow({x['c']}, {x['li']}.spotExponent);\n"
                f"        else\n            {x['s']} = 0.0;\n    }}\n")
    if choice == 2:
        return (f"    float {x['c']} = dot(normalize({x['li']}.spotDirection), -{x['L']});\n"
                f"    bool {x['s']}On = {x['li']}.spotCutoff == 180.0 || {x['c']} >= cos(radians({x['li']}.spotCutoff));\n"
                f"    float {x['s']} = {x['li']}.spotCutoff == 180.0 ? 1.0 : "
                f"({x['s']}On ? pow(max({x['c']}, 0.0), {x['li']}.spotExponent) : 0.0);\n")
    return (f"    float {x['s']} = 1.0;\n    float {x['c']} = cos(radians({x['li']}.spotCutoff));\n"
            f"    if ({x['li']}.spotCutoff < 180.0) {{\n"
            f"        float {x['d']}Angle = dot(-{x['L']}, normalize({x['li']}.spotDirection));\n"
            f"        {x['s']} = step({x['c']}, {x['d']}Angle) * pow(max({x['d']}Angle, 0.0), {x['li']}.spotExponent);\n"
            f"    }}\n")


def _terms(rng, x) -> str:
    """Ambient, diffuse and Blinn-Phong specular of one light, into x['t']."""
    choice = rng.randrange(4)
    if choice == 0:
        return (f"    float {x['ndl']} = max(dot({x['N']}, {x['L']}), 0.0);\n"
                f"    vec3 {x['H']} = normalize({x['L']} + {x['V']});\n"
                f"    float {x['nh']} = {x['ndl']} > 0.0 ? pow(max(dot({x['N']}, {x['H']}), 0.0), material.shininess) : 0.0;\n"
                f"    vec3 {x['t']} = {x['li']}.ambient.rgb * material.ambient.rgb\n"
                f"        + {x['ndl']} * {x['li']}.diffuse.rgb * material.diffuse.rgb\n"
                f"        + {x['nh']} * {x['li']}.specular.rgb * material.specular.rgb;\n")
    if choice == 1:
        return (f"    vec3 {x['t']} = material.ambient.rgb * {x['li']}.ambient.rgb;\n"
                f"    float {x['ndl']} = dot({x['L']}, {x['N']});\n    if ({x['ndl']} > 0.0)\n    {{\n"
                f"        {x['t']} += material.diffuse.rgb * {x['li']}.diffuse.rgb * {x['ndl']};\n"
                f"        float {x['nh']} = max(0.0, dot({x['N']}, normalize({x['V']} + {x['L']})));\n"
                f"        {x['t']} += material.specular.rgb * {x['li']}.specular.rgb * pow({x['nh']}, material.shininess);\n"
                f"    }}\n")
    if choice == 2:
        return (f"    vec3 {x['H']} = {x['L']} + {x['V']};\n    {x['H']} = normalize({x['H']});\n"
                f"    float {x['ndl']} = dot({x['N']}, {x['L']});\n"
                f"    float {x['nh']} = pow(clamp(dot({x['H']}, {x['N']}), 0.0, 1.0), material.shininess);\n"
                f"    {x['nh']} *= step(0.0, {x['ndl']});\n"
                f"    vec3 {x['t']} = vec3(0.0);\n    {x['t']} += {x['li']}.ambient.rgb * material.ambient.rgb;\n"
                f"    {x['t']} += clamp({x['ndl']}, 0.0, 1.0) * ({x['li']}.diffuse.rgb * material.diffuse.rgb);\n"
                f"    {x['t']} += {x['nh']} * ({x['li']}.specular.rgb * material.specular.rgb);\n")
    return (f"    vec3 {x['a']} = {x['li']}.ambient.rgb * material.ambient.rgb;\n"
            f"    vec3 {x['t']} = {x['a']};\n    float {x['ndl']} = dot({x['N']}, {x['L']});\n"
            f"    if ({x['ndl']} <= 0.0) {{\n        {x['ndl']} = 0.0;\n    }} else {{\n"
            f"        vec3 {x['H']} = normalize({x['L']} + {x['V']});\n"
            f"        float {x['nh']} = dot({x['N']}, {x['H']});\n"
            f"        if ({x['nh']} > 0.0)\n"
            f"            {x['t']} = {x['t']} + {x['li']}.specular.rgb * material.specular.rgb * pow({x['nh']}, material.shininess);\n"
            f"    }}\n    {x['t']} = {x['t']} + {x['ndl']} * material.diffuse.rgb * {x['li']}.diffuse.rgb;\n")


COMMENTS = ["// light {}", "// the {} part", "/* {} */", "// compute {}", "// {} of the equation", ""]


def independent_files(seed: int) -> dict[str, str]:
    """One student's phong.vert and phong.frag for lighting-terms, their own way (see the module's note)."""
    rng = random.Random(seed)
    x = _names(rng, ["N", "L", "V", "H", "P", "NR", "att", "s", "c", "d", "dist", "ndl", "nh", "t", "a", "li",
                     "i", "sum", "out", "f"])
    body_parts = [_light_vector(rng, x), _spot(rng, x), _terms(rng, x)]
    comment = rng.choice(COMMENTS)
    if comment:
        body_parts = [comment.format(w) + "\n" + p for w, p in zip(("vector", "spot", "terms"), body_parts)]
    one_light = "".join(body_parts)
    helper = rng.random() < 0.5
    view = rng.randrange(3)
    if view == 0:
        view_code = f"    vec3 {x['V']} = localViewer ? normalize(-{x['P']}) : vec3(0.0, 0.0, 1.0);\n"
    elif view == 1:
        view_code = (f"    vec3 {x['V']} = vec3(0.0, 0.0, 1.0);\n    if (localViewer)\n"
                     f"        {x['V']} = normalize(-{x['P']});\n")
    else:
        view_code = f"    vec3 {x['V']} = normalize(mix(vec3(0.0, 0.0, 1.0), -{x['P']}, float(localViewer)));\n"
    start = rng.choice([
        f"    vec3 {x['sum']} = material.emission.rgb + globalAmbient.rgb * material.ambient.rgb;\n",
        f"    vec3 {x['sum']} = material.ambient.rgb * globalAmbient.rgb;\n    {x['sum']} += material.emission.rgb;\n",
        f"    vec3 {x['sum']} = vec3(material.emission) + vec3(globalAmbient) * vec3(material.ambient);\n",
    ])
    finish = rng.choice([
        f"    {x['out']} = vec4(clamp({x['sum']}, 0.0, 1.0), material.diffuse.a);\n",
        f"    {x['out']} = vec4(min(max({x['sum']}, vec3(0.0)), vec3(1.0)), material.diffuse.a);\n",
        f"    {x['out']}.rgb = clamp({x['sum']}, vec3(0.0), vec3(1.0));\n    {x['out']}.a = material.diffuse.a;\n",
    ])
    loop_var = x["i"]
    if helper:
        function = (f"vec3 {x['f']}(Light {x['li']}, vec3 {x['P']}, vec3 {x['N']}, vec3 {x['V']})\n{{\n"
                    f"{one_light}    return {x['att']} * {x['s']} * {x['t']};\n}}\n\n")
        call = f"{x['sum']} += {x['f']}(lights[{loop_var}], {x['P']}, {x['N']}, {x['V']});"
        loop_body = f"        {call}\n"
    else:
        function = ""
        loop_body = (f"        Light {x['li']} = lights[{loop_var}];\n"
                     + "".join("    " + line + "\n" for line in one_light.splitlines())
                     + f"        {x['sum']} += {x['att']} * {x['s']} * {x['t']};\n")
    loop = rng.choice([
        f"    for (int {loop_var} = 0; {loop_var} < numLights; ++{loop_var}) {{\n{loop_body}    }}\n",
        f"    int {loop_var} = 0;\n    while ({loop_var} < numLights) {{\n{loop_body}        {loop_var}++;\n    }}\n",
        f"    for (int {loop_var} = 0; {loop_var} < 8; {loop_var}++) {{\n        if ({loop_var} >= numLights) break;\n"
        f"{loop_body}    }}\n",
    ])
    normal = rng.choice([f"    vec3 {x['N']} = normalize({x['NR']});\n",
                         f"    vec3 {x['N']} = {x['NR']} / length({x['NR']});\n"])
    structs, uniforms = DECLARATIONS.split("uniform Light", 1)
    uniforms = ("uniform Light" + uniforms).splitlines()
    rng.shuffle(uniforms)
    declarations = structs + "\n".join(uniforms) + "\n"
    frag = (f"#version 330 core\n{declarations}\nin vec3 {x['P']};\nin vec3 {x['NR']};\nout vec4 {x['out']};\n\n"
            f"{function}void main()\n{{\n{normal}{view_code}{start}{loop}{finish}}}\n")
    return {"phong.vert": VERTEX.format(pos=x["P"], nrm=x["NR"]), "phong.frag": frag}


def near_copy(files: dict[str, str], seed: int) -> dict[str, str]:
    """``files`` disguised: every name of the student's own renamed, helper functions moved
    after main, comments rewritten, the layout changed."""
    rng = random.Random(seed)
    fixed = set(re.findall(r"\b\w+\b", DECLARATIONS + VERTEX.replace("{", "").replace("}", ""))) | {
        "normalize", "dot", "max", "min", "pow", "clamp", "length", "cos", "radians", "step", "mix", "sqrt",
        "float", "vec3", "vec4", "mat3", "mat4", "bool", "int", "void", "main", "if", "else", "for", "while",
        "return", "break", "in", "out", "uniform", "struct", "version", "core", "rgb", "xyz", "w", "a",
        "gl_Position", "true", "false", "Light", "Material"}
    out = {}
    words = sorted({w for text in files.values() for w in re.findall(r"\b[A-Za-z_]\w*\b", text)} - fixed)
    renamed = {w: f"{w[:1]}{rng.choice(['Val', 'Vec', 'Tmp', 'X', 'Q'])}{k}" for k, w in enumerate(words)}
    for name, text in files.items():
        text = re.sub(r"\b[A-Za-z_]\w*\b", lambda m: renamed.get(m.group(), m.group()), text)
        text = re.sub(r"//[^\n]*|/\*.*?\*/", lambda m: "// " + rng.choice(["my own notes", "TODO tidy", "works now"]),
                      text, flags=re.S)
        # a helper before main moved after it, with a prototype in its place
        m = re.search(r"\n(vec3 \w+\([^)]*\))\n\{.*?\n\}\n\n", text, flags=re.S)
        if m:
            text = text[:m.start()] + f"\n{m.group(1)};\n\n" + text[m.end():] + "\n" + m.group(0)
        text = text.replace("    ", "\t").replace(" = ", "=").replace(", ", ",")
        out[name] = "// " + rng.choice(["lab 1", "my solution", "phong"]) + "\n" + text
    return out
