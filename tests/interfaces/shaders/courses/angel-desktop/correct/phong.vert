attribute vec4 vPosition;
attribute vec3 vNormal;

uniform mat4 modelViewMatrix;
uniform mat4 projectionMatrix;
uniform mat3 normalMatrix;
uniform vec4 lightPosition;

varying vec3 fN;
varying vec3 fE;
varying vec3 fL;

void main ()
{
    vec4 eyePosition = modelViewMatrix * vPosition;
    fN = normalize(normalMatrix * vNormal);
    fL = lightPosition.xyz - eyePosition.xyz * lightPosition.w;
    fE = -eyePosition.xyz;
    gl_Position = projectionMatrix * eyePosition;
}
