#version 330 core
// Correct variant: eye-space work split between the stages.  The vector to
// the eye is interpolated unnormalised (it is linear in P, so this is exact),
// the normal matrix comes from the Nmatrix uniform when the lab gives it, and
// the matrix product is written in the other order of evaluation.
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
out vec3 P;
out vec3 toEye;
out vec3 N;

void main()
{
    vec4 eye = VMmatrix * vec4(position, 1.0);
    P = eye.xyz;
    toEye = -eye.xyz;
    N = normalize(Nmatrix * normal);
    gl_Position = (Pmatrix * VMmatrix) * vec4(position, 1.0);
}
