#version 330 core
// Style a: one helper per light, summed over the lights that are switched on.
struct Light {
    vec4  ambient;
    vec4  diffuse;
    vec4  specular;
    vec4  position;
    vec3  spotDirection;
    float spotExponent;
    float spotCutoff;
    float constantAttenuation;
    float linearAttenuation;
    float quadraticAttenuation;
};
struct Material {
    vec4  ambient;
    vec4  diffuse;
    vec4  specular;
    vec4  emission;
    float shininess;
};

uniform Light lights[8];
uniform int numLights;
uniform Material material;
uniform vec4 globalAmbient;
uniform bool localViewer;

in vec3 eyePos;
in vec3 eyeNrm;
out vec4 fragColour;

float spotFactor(Light light, vec3 toLight)
{
    if (light.spotCutoff == 180.0)
        return 1.0;
    float cosAngle = dot(-toLight, normalize(light.spotDirection));
    if (cosAngle < cos(radians(light.spotCutoff)))
        return 0.0;
    return pow(max(cosAngle, 0.0), light.spotExponent);
}

vec3 shadeLight(Light light, vec3 pos, vec3 nrm, vec3 toEye)
{
    vec3 toLight;
    float attenuation = 1.0;
    if (light.position.w == 0.0) {
        toLight = normalize(light.position.xyz);
    } else {
        vec3 offset = light.position.xyz / light.position.w - pos;
        float dist = length(offset);
        toLight = offset / dist;
        attenuation = 1.0 / (light.constantAttenuation + light.linearAttenuation * dist
                             + light.quadraticAttenuation * dist * dist);
    }
    float spot = spotFactor(light, toLight);

    float lambert = dot(nrm, toLight);
    vec3 ambientPart = material.ambient.rgb * light.ambient.rgb;
    vec3 diffusePart = max(lambert, 0.0) * material.specular.rgb * light.diffuse.rgb;

    vec3 halfway = normalize(toLight + toEye);
    float facing = lambert > 0.0 ? 1.0 : 0.0;
    float highlight = pow(max(dot(nrm, halfway), 0.0), material.shininess);
    vec3 specularPart = facing * highlight * material.specular.rgb * light.specular.rgb;

    return attenuation * spot * (ambientPart + diffusePart + specularPart);
}

void main()
{
    vec3 nrm = normalize(eyeNrm);
    vec3 toEye = localViewer ? normalize(-eyePos) : vec3(0.0, 0.0, 1.0);

    vec3 colour = material.emission.rgb + material.ambient.rgb * globalAmbient.rgb;
    for (int i = 0; i < numLights; ++i)
        colour += shadeLight(lights[i], eyePos, nrm, toEye);

    fragColour = vec4(clamp(colour, 0.0, 1.0), material.diffuse.a);
}
