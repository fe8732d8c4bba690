#version 330 core
// Written against a tutorial's uniforms rather than the lab's interface.
uniform vec3 lightPos;
uniform vec3 lightColor;
uniform vec3 objectColor;
uniform float specularStrength;

in vec3 FragPos;
in vec3 Normal;
out vec4 FragColor;

void main()
{
    float ambientStrength = 0.1;
    vec3 ambient = ambientStrength * lightColor;
    vec3 norm = normalize(Normal);
    vec3 lightDir = normalize(lightPos - FragPos);
    vec3 diffuse = max(dot(norm, lightDir), 0.0) * lightColor;
    vec3 viewDir = normalize(-FragPos);
    vec3 halfwayDir = normalize(lightDir + viewDir);
    vec3 specular = specularStrength * pow(max(dot(norm, halfwayDir), 0.0), 32.0) * lightColor;
    FragColor = vec4((ambient + diffuse + specular) * objectColor, 1.0);
}
