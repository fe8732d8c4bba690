#version 330 core
struct Light {
    vec4 ambient, diffuse, specular, position;
    vec3 spotDirection;
    float spotExponent, spotCutoff;
    float constantAttenuation, linearAttenuation, quadraticAttenuation;
};
struct Material {
    vec4 ambient, diffuse, specular, emission;
    float shininess;
};
uniform Light lights[8];
uniform int numLights;
uniform Material material;
uniform vec4 globalAmbient;
uniform bool localViewer;

in vec3 vPos;
in vec3 vNormal;
out vec4 colour;

void main()
{
    vec3 N = normalize(vNormal);
    vec3 V = vec3(0.0, 0.0, 1.0);
    if (localViewer)
        V = normalize(-vPos);

    vec3 sum = material.emission.rgb + globalAmbient.rgb * material.ambient.rgb;
    for (int k = 0; k < numLights; k++) {
        Light lt = lights[k];
        vec3 L;
        float attenuation = 1.0;
        if (lt.position.w == 0.0) {
            L = normalize(lt.position.xyz);
        } else {
            vec3 d = lt.position.xyz / lt.position.w - vPos;
            float dist = length(d);
            L = d / dist;
            attenuation = 1.0 / (lt.constantAttenuation + dist * (lt.linearAttenuation + dist * lt.quadraticAttenuation));
        }
        float spotFactor = 1.0;
        if (lt.spotCutoff < 180.0) {
            float cosAngle = dot(-L, normalize(lt.spotDirection));
            // The angle to the axis against the cutoff, in degrees.
            if (degrees(acos(clamp(cosAngle, -1.0, 1.0))) > lt.spotCutoff)
                continue;
            spotFactor = pow(max(cosAngle, 0.0), lt.spotExponent);
        }
        vec3 contribution = lt.ambient.rgb * material.ambient.rgb;
        float lambert = dot(N, L);
        if (lambert > 0.0) {
            contribution += lambert * lt.diffuse.rgb * material.diffuse.rgb;
            vec3 H = normalize(L + V);
            float nh = max(dot(N, H), 0.0);
            contribution += pow(nh, 20.0) * lt.specular.rgb * material.specular.rgb;
        }
        sum += attenuation * spotFactor * contribution;
    }
    colour = vec4(min(max(sum, vec3(0.0)), vec3(1.0)), material.diffuse.a);
}
