#version 330 core
flat in vec4 vertexColour;
out vec4 fragColour;

void main()
{
    fragColour = vertexColour;
}
