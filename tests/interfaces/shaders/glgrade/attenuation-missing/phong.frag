#version 330 core
// One lighting loop over the glgrade Light array, point lights with attenuation.
struct Light {
    vec4 ambient; vec4 diffuse; vec4 specular; vec4 position;
    vec3 spotDirection; float spotExponent; float spotCutoff;
    float constantAttenuation; float linearAttenuation; float quadraticAttenuation;
};
struct Material { vec4 ambient; vec4 diffuse; vec4 specular; vec4 emission; float shininess; };
uniform Light lights[8];
uniform int numLights;
uniform Material material;
uniform vec4 globalAmbient;
uniform bool localViewer;
in vec3 vEye;
in vec3 vNormal;
out vec4 colour;

void main()
{
    vec3 N = normalize(vNormal);
    vec3 V = localViewer ? normalize(-vEye) : vec3(0.0, 0.0, 1.0);
    vec3 sum = material.emission.rgb + material.ambient.rgb * globalAmbient.rgb;
    for (int k = 0; k < numLights; k++) {
        vec3 L = lights[k].position.xyz;
        float attenuation = 1.0;
        if (lights[k].position.w != 0.0) {
            L = L / lights[k].position.w - vEye;
            float dist = length(L);
            attenuation = 1.0 / (lights[k].constantAttenuation + dist * (lights[k].linearAttenuation
                                 + dist * lights[k].quadraticAttenuation));
        }
        L = normalize(L);
        float lambert = max(dot(N, L), 0.0);
        float highlight = dot(N, L) > 0.0 ? pow(max(dot(N, normalize(L + V)), 0.0), material.shininess) : 0.0;
        sum += (material.ambient.rgb * lights[k].ambient.rgb
                              + lambert * material.diffuse.rgb * lights[k].diffuse.rgb
                              + highlight * material.specular.rgb * lights[k].specular.rgb);
    }
    colour = vec4(clamp(sum, 0.0, 1.0), material.diffuse.a);
}
