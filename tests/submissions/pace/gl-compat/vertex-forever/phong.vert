#version 120
// Pace calibration (grading/pace.py): a vertex for (;;) with a light body that never breaks.
varying vec3 eyeP;
varying vec3 eyeN;

void main()
{
    float drift = gl_Vertex.x;
    for (;;) {
        drift = drift * 0.5 + gl_Vertex.y;
        if (drift > 1e30)
            break;
    }
    eyeP = vec3(gl_ModelViewMatrix * gl_Vertex) + vec3(drift * 1e-9);
    eyeN = gl_NormalMatrix * gl_Normal;
    gl_Position = ftransform();
}
