attribute vec4 vPosition;
attribute vec4 vNormal;   // the application sends (nx, ny, nz, 0.0): a direction

uniform mat4 modelViewMatrix;
uniform mat4 projectionMatrix;
uniform vec4 lightPosition;

varying vec3 N, L, E;

void main()
{
    vec3 pos = (modelViewMatrix * vPosition).xyz;
    L = lightPosition.w == 0.0 ? lightPosition.xyz : lightPosition.xyz - pos;
    E = -pos;
    // No normal matrix: the objects are rigid or scaled alike on every axis, and w = 0
    // keeps the translation out of the normal.
    N = (modelViewMatrix * vNormal).xyz;
    gl_Position = projectionMatrix * modelViewMatrix * vPosition;
}
