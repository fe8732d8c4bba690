#version 330 core
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
out vec3 vP;
out vec3 vN;

void main()
{
    mat3 M = mat3(VMmatrix);
    // cofactor matrix = det * inverse transpose; the sign of det keeps mirrored normals outward
    mat3 C = mat3(cross(M[1], M[2]), cross(M[2], M[0]), cross(M[0], M[1]));
    float s = sign(determinant(M));
    vec4 e = VMmatrix * vec4(position, 1.0);
    vP = e.xyz;
    vN = normalize(s * (C * normal));
    gl_Position = Pmatrix * e;
}
