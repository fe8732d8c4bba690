#version 120
// Fixed-function course style: OpenGL's own state, lit per fragment in eye space.
varying vec3 ecPos;
varying vec3 ecNormal;

void main()
{
    ecPos = vec3(gl_ModelViewMatrix * gl_Vertex);
    ecNormal = normalize(gl_NormalMatrix * gl_Normal);
    gl_Position = ftransform();
}
