#version 330 core
// A student's Phong shading, written independently of the reference: the
// normal matrix is derived here (so it also works where Nmatrix is not given).
in vec3 position;
in vec3 normal;

uniform mat4 VMmatrix;
uniform mat4 Pmatrix;

out vec3 vPos;     // eye space
out vec3 vNormal;  // eye space, unit length at the vertex

void main()
{
    vec4 eyePos = VMmatrix * vec4(position, 1.0);
    mat3 normalMatrix = transpose(inverse(mat3(VMmatrix)));
    vec3 n = normalMatrix * normal;
    vNormal = n * inversesqrt(dot(n, n));
    vPos = eyePos.xyz / eyePos.w;
    gl_Position = Pmatrix * VMmatrix * vec4(position, 1.0);
}
