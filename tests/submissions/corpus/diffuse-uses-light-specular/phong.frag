#version 330 core
struct Material {
    vec4 ambient;
    vec4 diffuse;
    vec4 specular;
    vec4 emission;
    float shininess;
};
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

uniform Material material;
uniform Light lights[8];
uniform int numLights;
uniform vec4 globalAmbient;
uniform bool localViewer;

in vec3 FragPos;
in vec3 Normal;
out vec4 FragColor;

vec3 calcLight(Light light, vec3 norm, vec3 viewDir)
{
    vec3 lightDir;
    float attenuation = 1.0;
    if (light.position.w == 0.0) {
        lightDir = normalize(light.position.xyz);
    } else {
        vec3 toLight = light.position.xyz / light.position.w - FragPos;
        float dist = length(toLight);
        lightDir = toLight / dist;
        attenuation = 1.0 / (light.constantAttenuation + light.linearAttenuation * dist
                             + light.quadraticAttenuation * dist * dist);
    }
    float intensity = 1.0;
    if (light.spotCutoff != 180.0) {
        float theta = dot(-lightDir, normalize(light.spotDirection));
        if (theta < cos(radians(light.spotCutoff)))
            intensity = 0.0;
        else
            intensity = pow(max(theta, 0.0), light.spotExponent);
    }
    vec3 ambient = light.ambient.rgb * material.ambient.rgb;
    float diff = max(dot(norm, lightDir), 0.0);
    vec3 diffuse = light.specular.rgb * (diff * material.diffuse.rgb);
    vec3 specular = vec3(0.0);
    if (dot(norm, lightDir) > 0.0) {
        vec3 halfwayDir = normalize(lightDir + viewDir);
        float spec = pow(max(dot(norm, halfwayDir), 0.0), material.shininess);
        specular = light.specular.rgb * (spec * material.specular.rgb);
    }
    return attenuation * intensity * (ambient + diffuse + specular);
}

void main()
{
    vec3 norm = normalize(Normal);
    vec3 viewDir = localViewer ? normalize(-FragPos) : vec3(0.0, 0.0, 1.0);
    vec3 result = material.emission.rgb + globalAmbient.rgb * material.ambient.rgb;
    for (int i = 0; i < numLights; i++)
        result += calcLight(lights[i], norm, viewDir);
    FragColor = vec4(clamp(result, 0.0, 1.0), material.diffuse.a);
}
