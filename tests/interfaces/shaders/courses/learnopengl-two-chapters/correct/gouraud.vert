#version 330 core
// Gouraud shading, from the basic-lighting chapter's exercise: the lighting is done per
// vertex, with that chapter's plain uniform names.
layout (location = 0) in vec3 aPos;
layout (location = 1) in vec3 aNormal;

out vec3 LightingColor;

uniform mat4 model;
uniform mat4 view;
uniform mat4 projection;
uniform vec3 lightPos;
uniform vec3 viewPos;
uniform vec3 lightColor;
uniform vec3 lightAmbient;
uniform vec3 objectAmbient;
uniform vec3 objectColor;
uniform vec3 objectSpecular;
uniform float shininess;

void main()
{
    vec3 Position = vec3(model * vec4(aPos, 1.0));
    vec3 Normal = normalize(mat3(transpose(inverse(model))) * aNormal);
    gl_Position = projection * view * vec4(Position, 1.0);

    vec3 lightDir = normalize(lightPos - Position);
    vec3 viewDir = normalize(viewPos - Position);
    float diff = dot(Normal, lightDir);
    vec3 ambient = lightAmbient * objectAmbient;
    vec3 diffuse = max(diff, 0.0) * lightColor * objectColor;
    vec3 specular = diff > 0.0 ? pow(max(dot(Normal, normalize(lightDir + viewDir)), 0.0), shininess) * lightColor * objectSpecular : vec3(0.0);
    LightingColor = clamp(ambient + diffuse + specular, 0.0, 1.0);
}
