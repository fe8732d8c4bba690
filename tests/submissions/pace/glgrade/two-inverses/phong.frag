#version 330 core
// Pace calibration (grading/pace.py): correct, the long way round: the normal matrix and the eye are found with inverse() per fragment.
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
out vec4 colour;

// One light's ambient, diffuse and Blinn-Phong specular at eye-space point p, unit normal n.
vec3 shade(int i, vec3 p, vec3 n, vec3 v)
{
    Light s = lights[i];
    vec3 l = s.position.xyz;
    float att = 1.0;
    if (s.position.w != 0.0) {
        l = s.position.xyz / s.position.w - p;
        float d = length(l);
        att = 1.0 / (s.constantAttenuation + s.linearAttenuation * d + s.quadraticAttenuation * d * d);
    }
    l = normalize(l);
    if (s.spotCutoff <= 90.0) {
        float c = dot(-l, normalize(s.spotDirection));
        if (c < cos(radians(s.spotCutoff)))
            return vec3(0.0);
        att *= pow(max(c, 0.0), s.spotExponent);
    }
    float nl = dot(n, l);
    vec3 term = material.ambient.rgb * s.ambient.rgb;
    if (nl > 0.0) {
        term += nl * material.diffuse.rgb * s.diffuse.rgb;
        term += pow(max(dot(n, normalize(l + v)), 0.0), material.shininess) * material.specular.rgb * s.specular.rgb;
    }
    return att * term;
}

vec3 lit(vec3 p, vec3 n)
{
    vec3 v = localViewer ? normalize(-p) : vec3(0.0, 0.0, 1.0);
    vec3 sum = material.emission.rgb + material.ambient.rgb * globalAmbient.rgb;
    for (int i = 0; i < numLights; ++i)
        sum += shade(i, p, n, v);
    return sum;
}
uniform mat4 VMmatrix;
in vec3 objP;
in vec3 objN;

void main()
{
    mat3 toEye = mat3(VMmatrix);
    vec3 n = normalize(transpose(inverse(toEye)) * objN);
    vec3 p = vec3(VMmatrix * vec4(objP, 1.0));
    vec3 eyeInObject = vec3(inverse(VMmatrix) * vec4(0.0, 0.0, 0.0, 1.0));
    vec3 toViewer = toEye * (eyeInObject - objP);  // -p, found through the object's space
    vec3 v = localViewer ? normalize(toViewer) : vec3(0.0, 0.0, 1.0);
    vec3 sum = material.emission.rgb + material.ambient.rgb * globalAmbient.rgb;
    for (int i = 0; i < numLights; ++i)
        sum += shade(i, p, n, v);
    colour = vec4(clamp(sum, 0.0, 1.0), material.diffuse.a);
}
