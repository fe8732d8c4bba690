varying vec3 var_P;
varying vec3 var_N;

void main()
{
    var_P = (gl_ModelViewMatrix * gl_Vertex).xyz;   // eye-space point
    var_N = normalize(gl_NormalMatrix * gl_Normal);  // eye-space normal
    gl_Position = ftransform();
}
