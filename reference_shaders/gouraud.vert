#version 330 core
// Gouraud shading: lighting per vertex, the colour is interpolated.
#include "lighting.glsl"
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
smooth out vec4 vertexColour;

void main()
{
    vec4 p = VMmatrix * vec4(position, 1.0);
    vertexColour = lightColour(p.xyz, normalize(Nmatrix * normal));
    gl_Position = Pmatrix * p;
}
