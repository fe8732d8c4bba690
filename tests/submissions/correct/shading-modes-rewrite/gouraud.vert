#version 330 core
// Correct variant: per-vertex lighting written as a student would, with the
// light loop in a function and the normal matrix from the Nmatrix uniform.
struct Light {
    vec4 ambient; vec4 diffuse; vec4 specular; vec4 position;
    vec3 spotDirection; float spotExponent; float spotCutoff;
    float constantAttenuation; float linearAttenuation; float quadraticAttenuation;
};
struct Material { vec4 ambient; vec4 diffuse; vec4 specular; vec4 emission; float shininess; };
uniform Light lights[8];
uniform int numLights;
uniform Material material;
uniform vec4 globalAmbient;
uniform bool localViewer;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
in vec3 position;
in vec3 normal;
smooth out vec4 shade;

vec3 lightOne(int i, vec3 P, vec3 n, vec3 v)
{
    vec3 L;
    float att = 1.0;
    if (lights[i].position.w == 0.0) {
        L = normalize(lights[i].position.xyz);
    } else {
        vec3 toL = lights[i].position.xyz / lights[i].position.w - P;
        float d = length(toL);
        L = toL * (1.0 / d);
        att = 1.0 / (lights[i].constantAttenuation + (lights[i].linearAttenuation + lights[i].quadraticAttenuation * d) * d);
    }
    if (lights[i].spotCutoff != 180.0) {
        float cosA = dot(normalize(lights[i].spotDirection), -L);
        if (cosA < cos(radians(lights[i].spotCutoff)))
            return vec3(0.0);
        att *= pow(max(cosA, 0.0), lights[i].spotExponent);
    }
    float nl = dot(n, L);
    vec3 c = material.ambient.rgb * lights[i].ambient.rgb + max(nl, 0.0) * material.diffuse.rgb * lights[i].diffuse.rgb;
    if (nl > 0.0)
        c += pow(max(dot(n, normalize(L + v)), 0.0), material.shininess) * material.specular.rgb * lights[i].specular.rgb;
    return att * c;
}

void main()
{
    vec4 eye = VMmatrix * vec4(position, 1.0);
    vec3 n = normalize(Nmatrix * normal);
    vec3 v = localViewer ? normalize(-eye.xyz) : vec3(0.0, 0.0, 1.0);
    vec3 c = material.emission.rgb + globalAmbient.rgb * material.ambient.rgb;
    for (int i = 0; i < numLights; i++)
        c += lightOne(i, eye.xyz, n, v);
    shade = vec4(clamp(c, 0.0, 1.0), material.diffuse.a);
    gl_Position = Pmatrix * eye;
}
