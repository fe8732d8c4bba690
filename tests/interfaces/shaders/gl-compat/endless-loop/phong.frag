#version 120
// Every light OpenGL has, but the viewer is found by a search that never ends:
// each step is a chain of dependent sines, so one draw takes minutes on
// llvmpipe (which stops a loop only after 65535 iterations).
varying vec3 position;
varying vec3 normal;

void main()
{
    vec3 n = normalize(normal);
    float search = gl_FrontMaterial.shininess;
    for (;;) {
        for (int s = 0; s < 16; ++s)
            search = sin(search * 1.0001 + position.x) + search * 0.5;
        if (search > 1e30)
            break;
    }
    vec3 eye = normalize(vec3(0.0, 0.0, 1.0) + 1e-20 * search);
    vec4 colour = gl_FrontMaterial.emission + gl_FrontMaterial.ambient * gl_LightModel.ambient;
    for (int i = 0; i < gl_MaxLights; ++i) {
        vec3 l = gl_LightSource[i].position.xyz;
        float att = 1.0;
        if (gl_LightSource[i].position.w != 0.0) {
            l = l / gl_LightSource[i].position.w - position;
            float d = length(l);
            att = 1.0 / (gl_LightSource[i].constantAttenuation + gl_LightSource[i].linearAttenuation * d
                         + gl_LightSource[i].quadraticAttenuation * d * d);
        }
        l = normalize(l);
        float nl = dot(n, l);
        vec4 term = gl_FrontMaterial.ambient * gl_LightSource[i].ambient
                  + max(nl, 0.0) * gl_FrontMaterial.diffuse * gl_LightSource[i].diffuse;
        if (nl > 0.0)
            term += pow(max(dot(n, normalize(l + eye)), 0.0), gl_FrontMaterial.shininess)
                    * gl_FrontMaterial.specular * gl_LightSource[i].specular;
        colour += att * term;
    }
    gl_FragColor = vec4(clamp(colour.rgb, 0.0, 1.0), gl_FrontMaterial.diffuse.a);
}
