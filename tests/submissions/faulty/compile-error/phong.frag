#version 330 core
uniform vec4 globalAmbient;
out vec4 colour;

void main()
{
    vec3 c = globalAmbient.rgb
    colour = vec4(c, 1.0);
}
