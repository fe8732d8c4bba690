#version 330 core
// Normals lab: no Nmatrix is given, so it is derived here.
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
out vec3 vP;
out vec3 vN;

void main()
{
    vec4 eye = VMmatrix * vec4(position, 1.0);
    vP = eye.xyz;
    mat3 normalMatrix = inverse(mat3(VMmatrix));   // the transpose is forgotten
    vN = normalize(normalMatrix * normal);
    gl_Position = Pmatrix * eye;
}
