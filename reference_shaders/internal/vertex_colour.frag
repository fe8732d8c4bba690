#version 330 core
#ifdef FLAT
flat in vec4 vertexColour;
#else
smooth in vec4 vertexColour;
#endif
out vec4 fragColour;

void main()
{
    fragColour = vertexColour;
}
