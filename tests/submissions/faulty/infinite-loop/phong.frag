#version 330 core
// Never terminates: the exit condition depends on a uniform the grader sets to 0.
uniform vec4 globalAmbient;
out vec4 colour;
void main()
{
    float x = 0.0;
    for (int i = 0; i >= 0; i += int(globalAmbient.a > 2.0)) {
        x += 1.0;
        if (x < -1.0)
            break;
    }
    colour = vec4(x, 0.0, 0.0, 1.0);
}
