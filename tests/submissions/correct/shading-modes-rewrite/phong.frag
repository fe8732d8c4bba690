#version 330 core
// Correct variant: loops over all eight lights and skips the unused ones with
// continue; the spot test compares angles with acos; Blinn-Phong as usual.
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
in vec3 eyePos;
in vec3 eyeN;
out vec4 o;

void main()
{
    vec3 n = normalize(eyeN);
    vec3 v = localViewer ? normalize(vec3(0.0) - eyePos) : vec3(0.0, 0.0, 1.0);
    vec3 total = material.emission.rgb + material.ambient.rgb * globalAmbient.rgb;
    for (int i = 0; i < 8; ++i) {
        if (i >= numLights)
            continue;
        vec3 L;
        float att;
        if (lights[i].position.w == 0.0) {
            L = normalize(lights[i].position.xyz);
            att = 1.0;
        } else {
            vec3 toL = lights[i].position.xyz / lights[i].position.w - eyePos;
            float d = length(toL);
            L = normalize(toL);
            att = 1.0 / dot(vec3(lights[i].constantAttenuation, lights[i].linearAttenuation,
                                 lights[i].quadraticAttenuation), vec3(1.0, d, d * d));
        }
        float spot = 1.0;
        if (lights[i].spotCutoff <= 90.0) {
            float cosA = dot(-L, normalize(lights[i].spotDirection));
            float angle = acos(clamp(cosA, -1.0, 1.0));
            if (angle > radians(lights[i].spotCutoff))
                continue;
            spot = pow(max(cosA, 0.0), lights[i].spotExponent);
        }
        float nDotL = dot(n, L);
        vec3 light = material.ambient.rgb * lights[i].ambient.rgb;
        if (nDotL > 0.0) {
            light += nDotL * material.diffuse.rgb * lights[i].diffuse.rgb;
            vec3 H = normalize(L + v);
            light += pow(max(dot(n, H), 0.0), material.shininess) * material.specular.rgb * lights[i].specular.rgb;
        }
        total += att * spot * light;
    }
    o = vec4(clamp(total, 0.0, 1.0), material.diffuse.a);
}
