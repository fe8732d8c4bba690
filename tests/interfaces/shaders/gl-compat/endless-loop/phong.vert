#version 120
// OpenGL's built-in state: the matrices and the vertex come from glLoadMatrix/glVertexPointer.
varying vec3 position;
varying vec3 normal;

void main()
{
    position = vec3(gl_ModelViewMatrix * gl_Vertex);
    normal = normalize(gl_NormalMatrix * gl_Normal);
    gl_Position = ftransform();
}
