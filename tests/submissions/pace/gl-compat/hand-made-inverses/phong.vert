#version 120
// Pace calibration (grading/pace.py): the eye-space position, and the normal left in object space.
varying vec3 eyeP;
varying vec3 eyeN;
varying vec3 objN;

void main()
{
    eyeP = vec3(gl_ModelViewMatrix * gl_Vertex);
    eyeN = gl_NormalMatrix * gl_Normal;
    objN = gl_Normal;
    gl_Position = ftransform();
}
