#version 330 core
// WebGL-course style: short varying names, the normal matrix as given.
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
out vec3 vP;
out vec3 vN;

void main()
{
    vec4 eye = VMmatrix * vec4(position, 1.0);
    vP = eye.xyz;
    vN = normalize(Nmatrix * normal);
    gl_Position = Pmatrix * eye;
}
