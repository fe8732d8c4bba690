#version 330 core
// Style a: the vertex stage only moves the vertex and the normal into eye space.
in vec3 position;
in vec3 normal;

uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;

out vec3 eyePos;
out vec3 eyeNrm;

void main()
{
    vec4 p = VMmatrix * vec4(position, 1.0);
    eyePos = p.xyz;
    eyeNrm = normalize(Nmatrix * normal);
    gl_Position = Pmatrix * p;
}
