#version 330 core
// Does not finish in any sensible time.  llvmpipe ends any single loop after
// 65535 iterations, so each iteration is made expensive (64 dependent steps)
// and the result feeds the output, so the compiler cannot remove the loop.
uniform vec4 globalAmbient;
out vec4 colour;
#define SPIN spin = spin * 1.0000001 + sin(spin) * 1e-7 + gl_FragCoord.x;
#define SPIN4 SPIN SPIN SPIN SPIN
#define SPIN16 SPIN4 SPIN4 SPIN4 SPIN4
void main()
{
    float spin = globalAmbient.r;
    for (;;) {
        SPIN16 SPIN16 SPIN16 SPIN16
        if (spin < -1.0)
            break;
    }
    colour = vec4(spin, 0.0, 0.0, 1.0);
}
