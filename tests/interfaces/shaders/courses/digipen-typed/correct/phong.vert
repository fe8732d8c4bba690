#version 330 core
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;

uniform mat4 model;
uniform mat4 view;
uniform mat4 projection;

out vec3 worldPos;
out vec3 worldNormal;

void main()
{
    vec4 p = model * vec4(aPosition, 1.0);
    worldPos = p.xyz;
    worldNormal = transpose(inverse(mat3(model))) * aNormal;
    gl_Position = projection * view * p;
}
