#version 120
// OpenGL's built-in state, but each vertex first runs a search that never
// ends (a chain of dependent sines per step; llvmpipe stops a loop only
// after 65535 iterations).
varying vec3 position;
varying vec3 normal;

void main()
{
    float search = gl_Vertex.x;
    for (;;) {
        for (int s = 0; s < 16; ++s)
            search = sin(search * 1.0001 + gl_Vertex.y) + search * 0.5;
        if (search > 1e30)
            break;
    }
    position = vec3(gl_ModelViewMatrix * gl_Vertex) + 1e-20 * search;
    normal = normalize(gl_NormalMatrix * gl_Normal);
    gl_Position = ftransform();
}
