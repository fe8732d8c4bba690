precision mediump float;

uniform vec4 ambientProduct, diffuseProduct, specularProduct;
uniform float shininess;

varying vec3 N, L, E;

void main()
{
    vec3 n = normalize(N);
    vec3 l = normalize(L);
    vec3 h = normalize(l + normalize(E));

    vec4 ambient = ambientProduct;
    float Kd = max(dot(l, n), 0.0);
    vec4 diffuse = Kd * diffuseProduct;
    float Ks = pow(max(dot(n, h), 0.0), shininess);
    vec4 specular = Ks * specularProduct;
    if (dot(l, n) < 0.0) specular = vec4(0.0, 0.0, 0.0, 1.0);

    vec4 fColor = ambient + diffuse + specular;
    fColor.a = diffuseProduct.a;
    gl_FragColor = clamp(fColor, 0.0, 1.0);
}
