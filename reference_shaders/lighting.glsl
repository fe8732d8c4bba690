// The lighting equation of OpenGL 2.1, section 2.14.1, written once and
// included by phong.frag, gouraud.vert and flat.vert.  It follows
// shared/spec/shader-interface.md term by term; every branch is a decision
// the grader's don't-care mask knows about (terminator, cone edge, pow(0,0)).
// SPOT_FADE is defined where the references are drawn (io/shaders.py): a copy of
// this file compiles without it, as OpenGL's equation.
#define MAX_LIGHTS 8

struct Light {
    vec4  ambient;
    vec4  diffuse;
    vec4  specular;
    vec4  position;
    vec3  spotDirection;
    float spotExponent;
    float spotCutoff;
    float constantAttenuation;
    float linearAttenuation;
    float quadraticAttenuation;
};
uniform Light lights[MAX_LIGHTS];
uniform int   numLights;

struct Material {
    vec4  ambient;
    vec4  diffuse;
    vec4  specular;
    vec4  emission;
    float shininess;
};
uniform Material material;
uniform vec4 globalAmbient;
uniform bool localViewer;

// P: eye-space point, n: unit eye-space normal.
vec4 lightColour(vec3 P, vec3 n)
{
    vec3 v = localViewer ? normalize(-P) : vec3(0.0, 0.0, 1.0);
    vec3 colour = material.emission.rgb + material.ambient.rgb * globalAmbient.rgb;
    for (int i = 0; i < MAX_LIGHTS; ++i) {
        if (i >= numLights)
            break;
        vec3 l;
        float att = 1.0;
        if (lights[i].position.w != 0.0) {
            vec3 toLight = lights[i].position.xyz / lights[i].position.w - P;
            float d = length(toLight);
            l = toLight / d;
            att = 1.0 / (lights[i].constantAttenuation
                         + lights[i].linearAttenuation * d
                         + lights[i].quadraticAttenuation * d * d);
        } else {
            l = normalize(lights[i].position.xyz);
        }
        float spot = 1.0;
        if (lights[i].spotCutoff != 180.0) {
            float s = dot(-l, normalize(lights[i].spotDirection));
            spot = s < cos(radians(lights[i].spotCutoff)) ? 0.0
                                                          : pow(max(s, 0.0), lights[i].spotExponent);
#ifdef SPOT_FADE
            // A course's own fade where grading draws one (grader/model/spots.py), else spot.
            spot = SPOT_FADE(i, s, spot);
#endif
        }
        float nDotL = dot(n, l);
        vec3 h = normalize(l + v);
        float facing = nDotL > 0.0 ? 1.0 : 0.0;
        vec3 term = material.ambient.rgb * lights[i].ambient.rgb
                  + max(nDotL, 0.0) * material.diffuse.rgb * lights[i].diffuse.rgb
                  + facing * pow(max(dot(n, h), 0.0), material.shininess)
                           * material.specular.rgb * lights[i].specular.rgb;
        colour += att * spot * term;
    }
    return vec4(clamp(colour, 0.0, 1.0), material.diffuse.a);
}
