attribute vec4 vPosition;
attribute vec3 vNormal;

uniform mat4 modelViewMatrix;
uniform mat4 projectionMatrix;
uniform mat3 normalMatrix;
uniform vec4 lightPosition;

varying vec3 N, L, E;

void main()
{
    vec3 pos = (modelViewMatrix * vPosition).xyz;
    L = lightPosition.w == 0.0 ? lightPosition.xyz : lightPosition.xyz - pos;
    E = -pos;
    N = normalize(normalMatrix * vNormal);
    gl_Position = projectionMatrix * modelViewMatrix * vPosition;
}
