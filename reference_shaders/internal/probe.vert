#version 330 core
// Geometry probe: the same vertex transform as the references, writing what
// the rasteriser interpolates (eye-space position and unnormalised normal).
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
out vec3 eyePosition;
out vec3 eyeNormal;

void main()
{
    vec4 p = VMmatrix * vec4(position, 1.0);
    eyePosition = p.xyz;
    eyeNormal = normalize(Nmatrix * normal);  // as phong.vert
    gl_Position = Pmatrix * p;
}
