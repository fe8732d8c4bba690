#version 330 core
// The slip: the hard-edged spot of the chapter's first version kept after the cones were
// split, cut off at the inner cone (cutOff) with no fade out to outerCutOff, so the band
// between the cones is dark where the course fades it.
out vec4 FragColor;

in vec3 FragPos;
in vec3 Normal;

struct Material {
    vec3 ambient;
    vec3 diffuse;
    vec3 specular;
    float shininess;
};

struct Light {
    vec3 position;
    vec3 direction;
    float cutOff;
    float outerCutOff;
    vec3 ambient;
    vec3 diffuse;
    vec3 specular;
    float constant;
    float linear;
    float quadratic;
};

uniform vec3 viewPos;
uniform Material material;
uniform Light light;

void main()
{
    vec3 norm = normalize(Normal);
    vec3 lightDir = normalize(light.position - FragPos);
    float diff = max(dot(norm, lightDir), 0.0);
    vec3 viewDir = normalize(viewPos - FragPos);
    vec3 halfwayDir = normalize(lightDir + viewDir);
    float spec = diff > 0.0 ? pow(max(dot(norm, halfwayDir), 0.0), material.shininess) : 0.0;

    float theta = dot(lightDir, normalize(-light.direction));
    float intensity = theta > light.cutOff ? 1.0 : 0.0;
    float distance = length(light.position - FragPos);
    float attenuation = 1.0 / (light.constant + light.linear * distance + light.quadratic * (distance * distance));

    vec3 colour = light.ambient * material.ambient + light.diffuse * diff * material.diffuse
                + light.specular * spec * material.specular;
    FragColor = vec4(clamp(attenuation * intensity * colour, 0.0, 1.0), 1.0);
}
