precision mediump float;

struct Material {
    vec3 ka;   // ambient reflectivity
    vec3 kd;   // diffuse reflectivity
    vec3 ks;   // specular reflectivity
    float sf;  // shininess
};

struct SpotLight {
    vec3 position;             // eye coordinates
    vec3 direction;            // the way the spot points
    vec3 color;
    float cutOffAngle;         // half-angle of the cone, radians
    float angularAttenuation;  // exponent of the fall-off towards the edge
};

varying vec3 fragPosition;
varying vec3 fragNormal;
varying vec2 fragTexture;

uniform SpotLight light;
uniform Material material;
uniform sampler2D mysampler;

void main() {
    vec3 N = normalize(fragNormal);
    vec3 L = normalize(light.position - fragPosition);
    vec3 V = normalize(-fragPosition);
    vec3 H = normalize(L + V);
    float cosAngle = dot(-L, normalize(light.direction));
    float spot = cosAngle < cos(light.cutOffAngle) ? 0.0 : pow(max(cosAngle, 0.0), light.angularAttenuation);
    float LdotN = dot(L, N);
    vec3 diffuse = max(LdotN, 0.0) * material.kd * light.color;
    vec3 specular = LdotN > 0.0 ? pow(max(dot(N, H), 0.0), material.sf) * material.ks * light.color : vec3(0.0);
    vec3 texel = texture2D(mysampler, fragTexture).rgb;
    gl_FragColor = vec4(clamp(texel * spot * (diffuse + specular), 0.0, 1.0), 1.0);
}
