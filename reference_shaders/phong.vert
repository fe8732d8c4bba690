#version 330 core
// Phong shading, vertex stage: hand the eye-space position and normal to the
// rasteriser; lighting happens per fragment.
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
    // Normalised after the transform too: normals of different lengths would
    // otherwise pull the interpolated direction towards the longer ones.
    eyeNormal = normalize(Nmatrix * normal);
    gl_Position = Pmatrix * p;
}
