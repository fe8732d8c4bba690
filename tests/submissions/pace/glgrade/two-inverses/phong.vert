#version 330 core
// Pace calibration (grading/pace.py): hands the object-space position and normal on.
in vec3 position;
in vec3 normal;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
out vec3 objP;
out vec3 objN;

void main()
{
    objP = position;
    objN = normal;
    gl_Position = Pmatrix * VMmatrix * vec4(position, 1.0);
}
