#version 330 core
// One object colour for the ambient and diffuse terms, a Light struct with its own
// ambient, diffuse and specular colours, as LearnOpenGL's lighting-maps chapter reads
// them (light.ambient * the diffuse map's colour), with uniform colours for the maps.
out vec4 FragColor;

in vec3 Normal;
in vec3 FragPos;

struct Light {
    vec3 position;
    vec3 ambient;
    vec3 diffuse;
    vec3 specular;
};

uniform Light light;
uniform vec3 viewPos;
uniform vec3 objectColor;
uniform vec3 specularColor;
uniform float shininess;

void main()
{
    vec3 ambient = light.ambient * objectColor;

    vec3 norm = normalize(Normal);
    vec3 lightDir = normalize(light.position - FragPos);
    float diff = max(dot(norm, lightDir), 0.0);
    vec3 diffuse = light.diffuse * diff * objectColor;

    vec3 viewDir = normalize(viewPos - FragPos);
    vec3 halfwayDir = normalize(lightDir + viewDir);
    float spec = diff > 0.0 ? pow(max(dot(norm, halfwayDir), 0.0), shininess) : 0.0;
    vec3 specular = light.specular * spec * specularColor;

    FragColor = vec4(clamp(ambient + diffuse + specular, 0.0, 1.0), 1.0);
}
