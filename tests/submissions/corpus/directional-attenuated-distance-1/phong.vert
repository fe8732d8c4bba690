#version 330 core
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix, Pmatrix;
uniform mat3 Nmatrix;
out vec3 p;
out vec3 n;
void main() {
  vec4 e = VMmatrix * vec4(position, 1.0);
  p = e.xyz;
  n = normalize(Nmatrix * normal);
  gl_Position = Pmatrix * e;
}
