#version 450 core
// 4.50, not 3.30: from GLSL 4.30 on the fragment stage alone decides the interpolation,
// so the two stages need not repeat the flat qualifier to link.
flat in vec4 vertColour;
out vec4 fragColour;

void main()
{
    fragColour = vertColour;
}
