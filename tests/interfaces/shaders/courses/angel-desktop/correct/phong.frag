varying vec3 fN;
varying vec3 fE;
varying vec3 fL;

uniform vec4 ambientProduct;
uniform vec4 diffuseProduct;
uniform vec4 specularProduct;
uniform float shininess;

void main ()
{
    vec3 N = normalize(fN);
    vec3 E = normalize(fE);
    vec3 L = normalize(fL);
    vec3 H = normalize(L + E);
    float NdotL = dot(N, L);
    float Kd = max(NdotL, 0.0);
    float Ks = (NdotL < 0.0) ? 0.0 : pow(max(dot(N, H), 0.0), shininess);
    vec4 colour = ambientProduct + Kd * diffuseProduct + Ks * specularProduct;
    gl_FragColor = vec4(clamp(colour.rgb, 0.0, 1.0), diffuseProduct.a);
}
