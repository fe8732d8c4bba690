varying vec3 var_P;
varying vec3 var_N;

void main()
{
    vec4  Lp  = gl_LightSource[0].position;
    vec3  L   = Lp.xyz - var_P * Lp.w;
    float d   = length(L);
    float att = Lp.w == 0.0 ? 1.0 : 1.0 / (gl_LightSource[0].constantAttenuation
                                         + gl_LightSource[0].linearAttenuation * d
                                         + gl_LightSource[0].quadraticAttenuation * d * d);
    vec3  V   = vec3(0.0, 0.0, 1.0);
    vec3  N   = normalize(var_N);
    L = normalize(L);
    vec3  H   = normalize(L + V);

    vec4  A   = gl_FrontMaterial.ambient;
    vec4  D   = gl_FrontMaterial.diffuse;
    vec4  S   = gl_FrontMaterial.specular;
    float n   = gl_FrontMaterial.shininess;

    float kd  = max(dot(N, L), 0.0);
    float ks  = dot(N, L) > 0.0 ? pow(max(dot(N, H), 0.0), n) : 0.0;

    vec3  rgb = gl_FrontMaterial.emission.rgb + A.rgb * gl_LightModel.ambient.rgb
              + att * (A.rgb * gl_LightSource[0].ambient.rgb
                       + D.rgb * gl_LightSource[0].diffuse.rgb * kd
                       + S.rgb * gl_LightSource[0].specular.rgb * ks);
    gl_FragColor = vec4(clamp(rgb, 0.0, 1.0), D.a);
}
