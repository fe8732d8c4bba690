#version 120
// Pace calibration (grading/pace.py): correct, the long way round: GLSL 1.20 has no inverse(), so the normal matrix is the inverse transpose of the model-view's 3x3, made by hand per fragment three times (twice more to undo and redo it).
varying vec3 eyeP;
varying vec3 eyeN;

// Every light OpenGL has, at eye-space point p with unit normal n (unused lights are black).
vec4 lit(vec3 p, vec3 n)
{
    vec4 sum = gl_FrontMaterial.emission + gl_FrontMaterial.ambient * gl_LightModel.ambient;
    for (int i = 0; i < gl_MaxLights; ++i) {
        vec4 lp = gl_LightSource[i].position;
        vec3 l = lp.xyz;
        float att = 1.0;
        if (lp.w != 0.0) {
            l = lp.xyz / lp.w - p;
            float d = length(l);
            att = 1.0 / (gl_LightSource[i].constantAttenuation + d * (gl_LightSource[i].linearAttenuation
                         + d * gl_LightSource[i].quadraticAttenuation));
        }
        l = normalize(l);
        float nl = dot(n, l);
        vec4 term = gl_FrontMaterial.ambient * gl_LightSource[i].ambient;
        if (nl > 0.0) {
            term += nl * gl_FrontMaterial.diffuse * gl_LightSource[i].diffuse;
            float nh = max(dot(n, normalize(l + vec3(0.0, 0.0, 1.0))), 0.0);
            term += pow(nh, gl_FrontMaterial.shininess) * gl_FrontMaterial.specular * gl_LightSource[i].specular;
        }
        sum += att * term;
    }
    return sum;
}
varying vec3 objN;

// The inverse of m by its adjugate: columns from cross products of m's columns, over the determinant.
mat3 inverse3(mat3 m)
{
    vec3 a = cross(m[1], m[2]), b = cross(m[2], m[0]), c = cross(m[0], m[1]);
    float det = dot(m[0], a);
    return mat3(a.x, b.x, c.x, a.y, b.y, c.y, a.z, b.z, c.z) / det;
}

void main()
{
    mat3 mv = mat3(gl_ModelViewMatrix[0].xyz, gl_ModelViewMatrix[1].xyz, gl_ModelViewMatrix[2].xyz);
    mat3 normalMatrix = transpose(inverse3(mv));
    mat3 again = inverse3(inverse3(normalMatrix));  // the same matrix, found the long way
    gl_FragColor = vec4(clamp(lit(eyeP, normalize(again * objN)).rgb, 0.0, 1.0), gl_FrontMaterial.diffuse.a);
}
