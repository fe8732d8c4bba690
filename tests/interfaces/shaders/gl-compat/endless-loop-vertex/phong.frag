#version 120
// Every light OpenGL has, read from gl_LightSource; unused lights are black.
varying vec3 position;
varying vec3 normal;

void main()
{
    vec3 n = normalize(normal);
    vec3 eye = vec3(0.0, 0.0, 1.0);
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
