#version 330 core
// Fixed-function lighting (glLight / glMaterial) rewritten by hand.
#define MAXL 8
struct Light {
    vec4 ambient;
    vec4 diffuse;
    vec4 specular;
    vec4 position;
    vec3 spotDirection;
    float spotExponent;
    float spotCutoff;
    float constantAttenuation;
    float linearAttenuation;
    float quadraticAttenuation;
};
struct Material {
    vec4 ambient;
    vec4 diffuse;
    vec4 specular;
    vec4 emission;
    float shininess;
};
uniform Light lights[MAXL];
uniform int numLights;
uniform Material material;
uniform vec4 globalAmbient;
uniform bool localViewer;

in vec3 vEye;
in vec3 vN;
out vec4 fragColour;

void main()
{
    vec3 N = normalize(vN);
    vec3 V = vec3(0.0, 0.0, 1.0);
    if (localViewer)
        V = normalize(-vEye);
    vec4 sceneColour = material.emission;
    vec3 total = sceneColour.rgb;
    for (int i = 0; i < MAXL; i++) {
        if (i >= numLights)
            break;
        vec3 ambientProduct = lights[i].ambient.rgb * material.ambient.rgb;
        vec3 diffuseProduct = lights[i].diffuse.rgb * material.diffuse.rgb;
        vec3 specularProduct = lights[i].specular.rgb * material.specular.rgb;
        vec3 L;
        float attenuationFactor = 1.0;
        if (lights[i].position.w != 0.0) {
            vec3 lightPos = lights[i].position.xyz / lights[i].position.w;
            vec3 D = lightPos - vEye;
            float dist = length(D);
            L = D / dist;
            float kc = lights[i].constantAttenuation;
            float kl = lights[i].linearAttenuation;
            float kq = lights[i].quadraticAttenuation;
            attenuationFactor = 1.0 / (kc + kl * dist + kq * dist * dist);
        } else {
            L = normalize(lights[i].position.xyz);
        }
        float spotEffect = 1.0;
        if (lights[i].spotCutoff < 180.0) {
            float cosCone = cos(radians(lights[i].spotCutoff));
            float cosAngle = dot(-L, normalize(lights[i].spotDirection));
            spotEffect = cosAngle < cosCone ? 0.0 : pow(max(cosAngle, 0.0), lights[i].spotExponent);
        }
        float Kd = max(dot(L, N), 0.0);
        vec3 light = ambientProduct + globalAmbient.rgb * material.ambient.rgb + Kd * diffuseProduct;
        if (dot(L, N) > 0.0) {
            vec3 H = normalize(L + V);
            float Ks = pow(max(dot(N, H), 0.0), material.shininess);
            light += Ks * specularProduct;
        }
        total += attenuationFactor * spotEffect * light;
    }
    fragColour = vec4(clamp(total, 0.0, 1.0), material.diffuse.a);
}
