#version 330 core
smooth in vec4 vertexColour;
out vec4 fragColour;

void main()
{
    fragColour = vertexColour;
}
