#version 330 core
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
uniform Light lights[8];
uniform int numLights;
uniform Material material;
uniform vec4 globalAmbient;
uniform bool localViewer;

in vec3 FragPos;
in vec3 Normal;
out vec4 FragColor;

void main()
{
    vec3 norm = normalize(Normal);
    vec3 viewDir = localViewer ? normalize(-FragPos) : vec3(0.0, 0.0, 1.0);
    vec3 ambient = material.ambient.rgb * globalAmbient.rgb;
    vec3 diffuse = vec3(0.0);
    vec3 specular = vec3(0.0);
    for (int i = 0; i < numLights; i++) {
        vec3 lightDir;
        float atten = 1.0;
        if (lights[i].position.w == 0.0) {
            lightDir = normalize(lights[i].position.xyz);
        } else {
            vec3 toLight = lights[i].position.xyz / lights[i].position.w - FragPos;
            float dist = length(toLight);
            lightDir = toLight / dist;
            atten = 1.0 / (lights[i].constantAttenuation + lights[i].linearAttenuation * dist
                           + lights[i].quadraticAttenuation * dist * dist);
        }
        if (lights[i].spotCutoff != 180.0) {
            float cosTheta = dot(-lightDir, normalize(lights[i].spotDirection));
            atten *= cosTheta < cos(radians(lights[i].spotCutoff)) ? 0.0 : pow(max(cosTheta, 0.0), lights[i].spotExponent);
        }
        ambient += atten * material.ambient.rgb * lights[i].ambient.rgb;
        float diff = max(dot(norm, lightDir), 0.0);
        diffuse += atten * diff * material.diffuse.rgb * lights[i].diffuse.rgb;
        vec3 halfwayDir = normalize(lightDir + viewDir);
        float spec = diff > 0.0 ? pow(max(dot(norm, halfwayDir), 0.0), material.shininess) : 0.0;
        specular += atten * spec * material.specular.rgb * lights[i].specular.rgb;
    }
    vec3 result = material.emission.rgb + ambient + diffuse + specular;
    FragColor = vec4(clamp(result, 0.0, 1.0), 0.0);
}
