#version 330 core
// Geometry probe: the same vertex transform as the references, writing what
// the rasteriser interpolates (eye-space position and unnormalised normal).
in vec3 position;
in vec3 normal;
// The triangle's index in its object's vertex array, the same at its three corners, from a
// buffer of the grader's (gl/render.py).  Neither gl_PrimitiveID nor gl_VertexID / 3: with
// no geometry shader softpipe draws nothing at all for a program whose fragment shader
// reads gl_PrimitiveID, and its draw module restarts gl_VertexID at 0 every 4,095 vertices;
// an attribute is read alike by every driver.
in float triangle;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
uniform mat3 Nmatrix;
out vec3 eyePosition;
out vec3 eyeNormal;
flat out float triangleId;

void main()
{
    vec4 p = VMmatrix * vec4(position, 1.0);
    eyePosition = p.xyz;
    eyeNormal = normalize(Nmatrix * normal);  // as phong.vert
    triangleId = triangle;
    gl_Position = Pmatrix * p;
}
