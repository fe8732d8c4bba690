#version 330 core
// Eye-space lighting, LearnOpenGL style names.
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
out vec3 FragPos;
out vec3 Normal;

void main()
{
    FragPos = vec3(VMmatrix * vec4(position, 1.0));
    Normal = Nmatrix * normal;
    gl_Position = Pmatrix * vec4(FragPos, 1.0);
}
