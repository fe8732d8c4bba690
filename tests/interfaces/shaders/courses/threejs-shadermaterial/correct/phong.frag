// A ShaderMaterial's fragment shader, in view space.
struct PointLight {
    vec3 position;
    vec3 color;
};
uniform PointLight pointLights[1];
uniform vec3 ambientLightColor;
uniform vec3 diffuse;
uniform vec3 emissive;
uniform vec3 specular;
uniform float shininess;
uniform float opacity;
uniform sampler2D map;
uniform samplerCube envMap;
uniform float reflectivity;

varying vec3 vNormal;
varying vec3 vViewPosition;
varying vec2 vUv;

void main() {
    vec3 n = normalize(vNormal);
    vec3 v = normalize(-vViewPosition);
    vec3 l = normalize(pointLights[0].position - vViewPosition);
    vec3 h = normalize(l + v);
    vec3 diffuseColor = diffuse * texture2D(map, vUv).rgb;
    float nl = dot(n, l);
    vec3 outgoing = emissive + ambientLightColor * diffuseColor;
    outgoing += max(nl, 0.0) * diffuseColor * pointLights[0].color;
    if (nl > 0.0)
        outgoing += pow(max(dot(n, h), 0.0), shininess) * specular * pointLights[0].color;
    vec3 envColor = texture(envMap, reflect(-v, n)).rgb;
    outgoing += reflectivity * envColor;
    gl_FragColor = vec4(clamp(outgoing, 0.0, 1.0), opacity);
}
