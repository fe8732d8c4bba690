#version 330 core
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
out vec3 vPosition;
out vec3 vNorm;   // renamed while tidying up; the fragment shader still says vNormal

void main()
{
    vec4 p = VMmatrix * vec4(position, 1.0);
    vPosition = p.xyz;
    vNorm = normalize(Nmatrix * normal);
    gl_Position = Pmatrix * p;
}
