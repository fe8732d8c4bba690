#version 120
// Pace calibration (grading/pace.py): eye-space position and normal from the built-in state.
varying vec3 eyeP;
varying vec3 eyeN;

void main()
{
    eyeP = vec3(gl_ModelViewMatrix * gl_Vertex);
    eyeN = gl_NormalMatrix * gl_Normal;
    gl_Position = ftransform();
}
