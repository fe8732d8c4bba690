#version 330 core
// Lighting is done per fragment, so only the eye-space data are passed on.
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
out vec3 vEye;
out vec3 vN;

void main()
{
    vec4 eyeCoords = VMmatrix * vec4(position, 1.0);
    vEye = eyeCoords.xyz;
    vN = normalize(Nmatrix * normal);
    gl_Position = Pmatrix * eyeCoords;
}
