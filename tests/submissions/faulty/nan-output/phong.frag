#version 330 core
// Divides by a zero length: (0,0,0) / 0 is NaN on every pixel.
uniform vec4 globalAmbient;
in vec3 vPos;
out vec4 colour;
void main()
{
    vec3 zero = vPos - vPos;
    colour = vec4(zero / length(zero) + globalAmbient.rgb, 1.0);
}
