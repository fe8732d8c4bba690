#version 330 core
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
out vec3 vP;
out vec3 vN;

void main()
{
    vec4 e = VMmatrix * vec4(position, 1.0);
    vP = e.xyz;
    vN = normalize(Nmatrix * normal);
    gl_Position = Pmatrix * e;
}
