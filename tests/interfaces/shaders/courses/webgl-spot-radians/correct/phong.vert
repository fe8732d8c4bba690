attribute vec3 aPosition;
attribute vec3 aNormal;
attribute vec2 aTexture;

uniform mat4 modelViewMatrix;
uniform mat4 projectionMatrix;
uniform mat3 normalMatrix;

varying vec3 fragPosition;
varying vec3 fragNormal;
varying vec2 fragTexture;

void main() {
    vec4 p = modelViewMatrix * vec4(aPosition, 1.0);
    fragPosition = p.xyz;
    fragNormal = normalMatrix * aNormal;
    fragTexture = aTexture;
    gl_Position = projectionMatrix * p;
}
