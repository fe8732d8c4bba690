#version 330 core
// Correct variant: the normal matrix is the cofactor matrix of mat3(VMmatrix)
// (columns from cross products, as in the lecture's adjoint method) with the
// determinant's sign, so mirrored models keep outward normals; no Nmatrix.
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
out vec3 eyePos;
out vec3 eyeN;

void main()
{
    mat3 m = mat3(VMmatrix);
    mat3 cof = mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1]));
    float s = sign(determinant(m));
    vec3 n = s * (cof * normal);
    eyeN = n / length(n);
    vec4 e = VMmatrix * vec4(position, 1.0);
    eyePos = vec3(e);
    gl_Position = Pmatrix * e;
}
