#version 120
varying vec3 ecPos;
varying vec3 ecNormal;

void main()
{
    vec3 n = normalize(ecNormal);
    vec3 eye = vec3(0.0, 0.0, 1.0);   // OpenGL's default infinite viewer
    vec4 colour = gl_FrontMaterial.emission + gl_FrontMaterial.ambient * gl_LightModel.ambient;

    for (int i = 0; i < gl_MaxLights; i++) {
        vec3 l;
        float att = 1.0;
        if (gl_LightSource[i].position.w == 0.0) {
            l = normalize(gl_LightSource[i].position.xyz);
        } else {
            vec3 d = gl_LightSource[i].position.xyz / gl_LightSource[i].position.w - ecPos;
            float dist = length(d);
            l = d / dist;
            att = 1.0 / (gl_LightSource[i].constantAttenuation
                         + gl_LightSource[i].linearAttenuation * dist
                         + gl_LightSource[i].quadraticAttenuation * dist * dist);
        }
        if (gl_LightSource[i].spotCutoff <= 90.0) {
            float spotCos = dot(-l, normalize(gl_LightSource[i].spotDirection));
            if (spotCos < gl_LightSource[i].spotCosCutoff)
                att = 0.0;
            else
                att *= pow(max(spotCos, 0.0), gl_LightSource[i].spotExponent);
        }
        float nDotL = max(dot(n, l), 0.0);
        vec3 h = normalize(l + eye);
        float nDotH = max(dot(n, h), 0.0);
        float pf = nDotL > 0.0 ? pow(nDotH, gl_FrontMaterial.shininess) * nDotL : 0.0;

        colour += att * (gl_FrontLightProduct[i].ambient
                         + gl_FrontLightProduct[i].diffuse * nDotL
                         + gl_FrontLightProduct[i].specular * pf);
    }
    gl_FragColor = vec4(clamp(colour.rgb, 0.0, 1.0), gl_FrontMaterial.diffuse.a);
}
