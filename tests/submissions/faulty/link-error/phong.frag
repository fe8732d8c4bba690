#version 330 core
in vec4 eyeNormal;   // declared vec3 in the vertex shader: the stages do not link
out vec4 colour;
void main()
{
    colour = vec4(eyeNormal.xyz, 1.0);
}
