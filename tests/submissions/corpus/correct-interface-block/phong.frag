#version 330 core
struct Light {
    vec4 ambient, diffuse, specular, position;
    vec3 spotDirection;
    float spotExponent, spotCutoff;
    float constantAttenuation, linearAttenuation, quadraticAttenuation;
};
struct Material { vec4 ambient, diffuse, specular, emission; float shininess; };
uniform Light lights[8];
uniform int numLights;
uniform Material material;
uniform vec4 globalAmbient;
uniform bool localViewer;

in VertexData {
    vec3 eyePos;
    vec3 eyeNormal;
} fs_in;
layout(location = 0) out vec4 outColor;

vec3 shadeLight(Light L, vec3 N, vec3 V)
{
    vec3 toL = L.position.xyz;
    float k = 1.0;
    if (L.position.w != 0.0) {
        toL = L.position.xyz / L.position.w - fs_in.eyePos;
        float d = length(toL);
        k = 1.0 / (L.constantAttenuation + L.linearAttenuation * d + L.quadraticAttenuation * d * d);
    }
    vec3 Ldir = normalize(toL);
    if (L.spotCutoff != 180.0) {
        float c = dot(-Ldir, normalize(L.spotDirection));
        if (c < cos(radians(L.spotCutoff)))
            return vec3(0.0);
        k *= pow(max(c, 0.0), L.spotExponent);
    }
    float ndl = dot(N, Ldir);
    vec3 c = material.ambient.rgb * L.ambient.rgb + max(ndl, 0.0) * material.diffuse.rgb * L.diffuse.rgb;
    if (ndl > 0.0) {
        vec3 H = normalize(Ldir + V);
        c += pow(max(dot(N, H), 0.0), material.shininess) * material.specular.rgb * L.specular.rgb;
    }
    return k * c;
}

void main()
{
    vec3 N = normalize(fs_in.eyeNormal);
    vec3 V = localViewer ? normalize(-fs_in.eyePos) : vec3(0.0, 0.0, 1.0);
    vec3 c = material.emission.rgb + material.ambient.rgb * globalAmbient.rgb;
    for (int i = 0; i < 8; ++i) {
        if (i < numLights)
            c += shadeLight(lights[i], N, V);
    }
    outColor = vec4(clamp(c, 0.0, 1.0), material.diffuse.a);
}
