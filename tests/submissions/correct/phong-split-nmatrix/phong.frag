#version 330 core
#define MAX_LIGHTS 8
struct Light {
    vec4 ambient; vec4 diffuse; vec4 specular; vec4 position;
    vec3 spotDirection; float spotExponent; float spotCutoff;
    float constantAttenuation; float linearAttenuation; float quadraticAttenuation;
};
struct Material { vec4 ambient; vec4 diffuse; vec4 specular; vec4 emission; float shininess; };
uniform Light lights[MAX_LIGHTS];
uniform int numLights;
uniform Material material;
uniform vec4 globalAmbient;
uniform bool localViewer;
in vec3 P;
in vec3 toEye;
in vec3 N;
out vec4 result;

vec3 ambientPart(int i)  { return lights[i].ambient.rgb * material.ambient.rgb; }

vec3 diffusePart(int i, float nl) { return nl * (lights[i].diffuse.rgb * material.diffuse.rgb); }

void main()
{
    vec3 n = N * inversesqrt(dot(N, N));
    vec3 v = localViewer ? toEye * inversesqrt(dot(toEye, toEye)) : vec3(0, 0, 1);
    vec3 c = vec3(0.0);
    int i = 0;
    while (i < numLights) {
        vec4 lp = lights[i].position;
        vec3 l = lp.xyz;
        float k = 1.0;
        if (lp.w != 0.0) {
            vec3 d = lp.xyz / lp.w - P;
            float dist2 = dot(d, d);
            float dist = sqrt(dist2);
            l = d * inversesqrt(dist2);
            k = 1.0 / (lights[i].constantAttenuation + lights[i].linearAttenuation * dist
                       + lights[i].quadraticAttenuation * dist2);
        } else {
            l = l * inversesqrt(dot(l, l));
        }
        if (lights[i].spotCutoff != 180.0) {
            float s = dot(-l, normalize(lights[i].spotDirection));
            k *= (s >= cos(radians(lights[i].spotCutoff))) ? pow(max(s, 0.0), lights[i].spotExponent) : 0.0;
        }
        float nl = max(dot(n, l), 0.0);
        vec3 h = normalize(l + v);
        vec3 spec = dot(n, l) > 0.0
            ? pow(max(dot(n, h), 0.0), material.shininess) * lights[i].specular.rgb * material.specular.rgb
            : vec3(0.0);
        c += k * (ambientPart(i) + diffusePart(i, nl) + spec);
        i++;
    }
    c += material.emission.rgb;
    c += globalAmbient.rgb * material.ambient.rgb;
    result = vec4(clamp(c, vec3(0.0), vec3(1.0)), material.diffuse.a);
}
