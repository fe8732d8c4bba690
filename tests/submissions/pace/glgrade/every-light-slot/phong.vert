#version 330 core
// Pace calibration (grading/pace.py): a plain vertex stage, eye-space position and normal.
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
out vec3 eyeP;
out vec3 eyeN;

void main()
{
    vec4 p = VMmatrix * vec4(position, 1.0);
    eyeP = p.xyz;
    eyeN = Nmatrix * normal;
    gl_Position = Pmatrix * p;
}
