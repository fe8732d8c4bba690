#version 330 core
// Pace calibration (grading/pace.py): a vertex for (;;) with a light body that never breaks.
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
out vec3 eyeP;
out vec3 eyeN;

void main()
{
    float drift = position.x;
    for (;;) {
        drift = drift * 0.5 + position.y;
        if (drift > 1e30)
            break;
    }
    vec4 p = VMmatrix * vec4(position, 1.0);
    eyeP = p.xyz + vec3(drift * 1e-9);
    eyeN = Nmatrix * normal;
    gl_Position = Pmatrix * p;
}
