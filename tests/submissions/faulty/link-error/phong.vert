#version 330 core
in vec3 position;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
out vec3 eyeNormal;
void main()
{
    eyeNormal = vec3(0.0, 0.0, 1.0);
    gl_Position = Pmatrix * VMmatrix * vec4(position, 1.0);
}
