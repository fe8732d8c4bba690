#version 330 core
// Varyings in an interface block, as some courses teach.
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
out VertexData {
    vec3 eyePos;
    vec3 eyeNormal;
} vs_out;

void main()
{
    vec4 p = VMmatrix * vec4(position, 1.0);
    vs_out.eyePos = p.xyz;
    vs_out.eyeNormal = Nmatrix * normal;
    gl_Position = Pmatrix * p;
}
