#version 330 core
// Flat shading: the lighting equation per vertex, not interpolated: each triangle
// takes the colour of its provoking (last) vertex.
in vec3 position;
in vec3 normal;

uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;

struct Light {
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

flat out vec4 vColour;

// OpenGL's lighting equation at eye-space point P with unit normal N.
vec4 lit(vec3 P, vec3 N)
{
    vec3 V = localViewer ? normalize(-P) : vec3(0.0, 0.0, 1.0);
    vec3 total = material.emission.rgb + globalAmbient.rgb * material.ambient.rgb;
    for (int k = 0; k < numLights; ++k) {
        vec3 toLight = lights[k].position.xyz;
        float attenuation = 1.0;
        if (lights[k].position.w != 0.0) {
            toLight = lights[k].position.xyz / lights[k].position.w - P;
            float d = length(toLight);
            attenuation = 1.0 / (lights[k].constantAttenuation + lights[k].linearAttenuation * d
                                 + lights[k].quadraticAttenuation * d * d);
        }
        vec3 L = normalize(toLight);
        float spot = 1.0;
        if (lights[k].spotCutoff != 180.0) {
            float s = dot(-L, normalize(lights[k].spotDirection));
            spot = s < cos(radians(lights[k].spotCutoff)) ? 0.0 : pow(max(s, 0.0), lights[k].spotExponent);
        }
        float diffuse = dot(N, L);
        vec3 term = material.ambient.rgb * lights[k].ambient.rgb;
        if (diffuse > 0.0) {
            term += diffuse * material.diffuse.rgb * lights[k].diffuse.rgb;
            float highlight = max(dot(N, normalize(L + V)), 0.0);
            term += pow(highlight, 20.0) * material.specular.rgb * lights[k].specular.rgb;
        }
        total += attenuation * spot * term;
    }
    return vec4(clamp(total, 0.0, 1.0), material.diffuse.a);
}

void main()
{
    vec4 eye = VMmatrix * vec4(position, 1.0);
    vColour = lit(eye.xyz / eye.w, normalize(Nmatrix * normal));
    gl_Position = Pmatrix * eye;
}
