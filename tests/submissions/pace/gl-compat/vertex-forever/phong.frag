#version 120
// Pace calibration (grading/pace.py): correct lighting; the runaway loop is in the vertex stage.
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

void main()
{
    gl_FragColor = vec4(clamp(lit(eyeP, normalize(eyeN)).rgb, 0.0, 1.0), gl_FrontMaterial.diffuse.a);
}
