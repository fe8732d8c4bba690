#version 330 core
// glgrade's interface: eye space, VMmatrix/Pmatrix/Nmatrix.
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
out vec3 vEye;
out vec3 vNormal;

void main()
{
    vec4 eye = VMmatrix * vec4(position, 1.0);
    vEye = eye.xyz;
    vNormal = normalize(Nmatrix * normal);
    gl_Position = Pmatrix * eye;
}
