#version 330 core
// Phong shading, fragment stage: the interpolated normal is shorter than 1,
// so it is renormalised before lighting.
#include "lighting.glsl"
in vec3 eyePosition;
in vec3 eyeNormal;
out vec4 fragColour;

void main()
{
    fragColour = lightColour(eyePosition, normalize(eyeNormal));
}
