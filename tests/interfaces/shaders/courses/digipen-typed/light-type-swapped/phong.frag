#version 330 core
// One struct for every kind of light; `type` says which fields count.
struct Light {
    int type;            // 0 directional, 1 point, 2 spot
    vec3 direction;      // directional and spot: the way the light shines
    vec3 position;       // point and spot
    float constant;
    float linear;
    float quadratic;
    float innerCut;      // spot only (not used by this exercise)
    float outerCut;
    vec3 ambient;
    vec3 diffuse;
    vec3 specular;
};

struct Material {
    vec3 ambient;
    vec3 diffuse;
    vec3 specular;
    float shininess;
};

const int MAX_LIGHTS = 4;
uniform Light lights[MAX_LIGHTS];
uniform int numLights;
uniform Material material;
uniform vec3 globalAmbient;
uniform vec3 viewPos;

in vec3 worldPos;
in vec3 worldNormal;
out vec4 fragColor;

vec3 shade(int i, vec3 n, vec3 v)
{
    vec3 l;
    float att = 1.0;
    if (lights[i].type == 1) {
        l = normalize(-lights[i].direction);
    } else {
        vec3 d = lights[i].position - worldPos;
        float dist = length(d);
        l = d / dist;
        att = 1.0 / (lights[i].constant + lights[i].linear * dist + lights[i].quadratic * dist * dist);
    }
    float nl = dot(n, l);
    vec3 h = normalize(l + v);
    vec3 a = material.ambient * lights[i].ambient;
    vec3 dif = max(nl, 0.0) * material.diffuse * lights[i].diffuse;
    vec3 s = nl > 0.0 ? pow(max(dot(n, h), 0.0), material.shininess) * material.specular * lights[i].specular : vec3(0.0);
    return att * (a + dif + s);
}

void main()
{
    vec3 n = normalize(worldNormal);
    vec3 v = normalize(viewPos - worldPos);
    vec3 sum = material.ambient * globalAmbient;
    for (int i = 0; i < numLights; ++i)
        sum += shade(i, n, v);
    fragColor = vec4(clamp(sum, 0.0, 1.0), 1.0);
}
