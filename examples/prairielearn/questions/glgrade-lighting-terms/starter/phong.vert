#version 330 core
// Starter: transforms the vertex and hands nothing else on.  Pass the
// eye-space position and normal to the fragment shader and light there.
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;

void main()
{
    gl_Position = Pmatrix * VMmatrix * vec4(position, 1.0);
}
