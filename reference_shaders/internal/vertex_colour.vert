#version 330 core
// Rasterises colours computed elsewhere (the float64 per-vertex oracle).
in vec3 position;
in vec4 colour;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
#ifdef FLAT
flat out vec4 vertexColour;
#else
smooth out vec4 vertexColour;
#endif

void main()
{
    vertexColour = colour;
    gl_Position = Pmatrix * (VMmatrix * vec4(position, 1.0));
}
