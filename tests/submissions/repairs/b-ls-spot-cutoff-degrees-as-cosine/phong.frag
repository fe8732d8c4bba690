#version 330 core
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
in vec3 vP;
in vec3 vN;
out vec4 outColor;

void main()
{
    vec3 N = normalize(vN);
    vec3 V = localViewer ? normalize(-vP) : vec3(0, 0, 1);
    vec3 c = material.emission.rgb;
    c += material.ambient.rgb * globalAmbient.rgb;
    int i = 0;
    while (i < numLights) {
        vec4 lp = lights[i].position;
        vec3 L = lp.w == 0.0 ? lp.xyz : lp.xyz / lp.w - vP;
        float d = length(L);
        L = normalize(L);
        float att = lp.w == 0.0 ? 1.0 : 1.0 / (lights[i].constantAttenuation + d * lights[i].linearAttenuation + d * d * lights[i].quadraticAttenuation);
        float sp = 1.0;
        if (lights[i].spotCutoff != 180.0) {
            float s = dot(-L, normalize(lights[i].spotDirection));
            sp = s < lights[i].spotCutoff ? 0.0 : pow(max(s, 0.0), lights[i].spotExponent);
        }
        float ndl = dot(N, L);
        vec3 H = normalize(L + V);
        float ndh = max(dot(N, H), 0.0);
        vec3 a = material.ambient.rgb * lights[i].ambient.rgb;
        vec3 dif = max(ndl, 0.0) * material.diffuse.rgb * lights[i].diffuse.rgb;
        vec3 spec = ndl > 0.0 ? pow(ndh, material.shininess) * material.specular.rgb * lights[i].specular.rgb : vec3(0);
        c += att * sp * (a + dif + spec);
        i++;
    }
    outColor = vec4(min(c, vec3(1.0)), material.diffuse.a);
}
