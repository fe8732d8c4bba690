#version 330 core
// Writes eye position + object id and eye normal + triangle id into two
// float targets; ids are exact in float32 below 2^24.
in vec3 eyePosition;
in vec3 eyeNormal;
flat in float triangleId;
uniform float objectId;
layout(location = 0) out vec4 positionOut;
layout(location = 1) out vec4 normalOut;

void main()
{
    positionOut = vec4(eyePosition, objectId);
    normalOut = vec4(eyeNormal, triangleId);
}
