#version 330 core
out vec4 FragColor;

in vec3 Normal;
in vec3 FragPos;

struct Material {
    vec3 ambient;
    vec3 diffuse;
    vec3 specular;
    float shininess;
};

uniform vec3 lightPos;
uniform vec3 viewPos;
uniform vec3 lightColor;
uniform Material material;

void main()
{
    // ambient: a tenth of the light's colour
    float ambientStrength = 0.1;
    vec3 ambient = ambientStrength * lightColor * material.ambient;

    // diffuse
    vec3 norm = normalize(Normal);
    vec3 lightDir = normalize(lightPos - FragPos);
    float diff = max(dot(norm, lightDir), 0.0);
    vec3 diffuse = diff * lightColor * material.diffuse;

    // specular (Blinn), none from behind
    vec3 viewDir = normalize(viewPos - FragPos);
    vec3 halfwayDir = normalize(lightDir + viewDir);
    float spec = dot(norm, lightDir) > 0.0 ? pow(max(dot(norm, halfwayDir), 0.0), material.shininess) : 0.0;
    vec3 specular = spec * lightColor * material.specular;

    FragColor = vec4(clamp(ambient + diffuse + specular, 0.0, 1.0), 1.0);
}
