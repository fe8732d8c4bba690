precision mediump float;

uniform vec4 ambientProduct, diffuseProduct, specularProduct;
uniform float shininess;

varying vec3 N, L, E;

void main()
{
    vec3 n = normalize(N);
    vec3 l = normalize(L);
    vec3 h = normalize(l + normalize(E));
    float kd = dot(n, l);
    vec4 ambient = ambientProduct;
    vec4 diffuse = max(kd, 0.0) * diffuseProduct;
    vec4 specular = kd > 0.0 ? pow(max(dot(n, h), 0.0), shininess) * specularProduct : vec4(0.0);
    gl_FragColor = vec4(clamp((ambient + diffuse + specular).rgb, 0.0, 1.0), diffuseProduct.a);
}
