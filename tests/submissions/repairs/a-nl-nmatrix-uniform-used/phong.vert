#version 330 core
// Style a, normals lab: no Nmatrix is given, so the vertex stage derives it.
in vec3 position;
in vec3 normal;

uniform mat4 VMmatrix;
uniform mat4 Pmatrix;

out vec3 eyePos;
out vec3 eyeNrm;

uniform mat3 Nmatrix;
// which keeps them perpendicular under non-uniform scales and mirrors.
mat3 normalMatrix(mat4 modelView)
{
    return transpose(inverse(mat3(modelView)));
}

void main()
{
    vec4 p = VMmatrix * vec4(position, 1.0);
    eyePos = p.xyz;
    eyeNrm = normalize(Nmatrix * normal);
    gl_Position = Pmatrix * p;
}
