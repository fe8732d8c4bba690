attribute vec3 aPosition;
attribute vec3 aNormal;

uniform mat4 uProjMatrix;
uniform mat4 uViewMatrix;
uniform mat4 uModelMatrix;

varying vec3 vNormal;
varying vec3 vPos;

void main()
{
	vec4 world = uModelMatrix * vec4(aPosition, 1.0);
	gl_Position = uProjMatrix * uViewMatrix * world;
	// No inverse() before GLSL 1.40: for a model matrix T * R * S the inverse
	// transpose of its upper 3x3 is R * S^-1, each column divided by its squared length.
	vec3 c0 = uModelMatrix[0].xyz, c1 = uModelMatrix[1].xyz, c2 = uModelMatrix[2].xyz;
	vNormal = normalize(c0 * (aNormal.x / dot(c0, c0)) + c1 * (aNormal.y / dot(c1, c1)) + c2 * (aNormal.z / dot(c2, c2)));
	vPos = world.xyz;
}
