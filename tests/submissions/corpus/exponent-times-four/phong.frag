#version 330 core
struct Light { vec4 ambient, diffuse, specular, position; vec3 spotDirection;
               float spotExponent, spotCutoff, constantAttenuation, linearAttenuation, quadraticAttenuation; };
struct Material { vec4 ambient, diffuse, specular, emission; float shininess; };
uniform Light lights[8];
uniform int numLights;
uniform Material material;
uniform vec4 globalAmbient;
uniform bool localViewer;
in vec3 p;
in vec3 n;
out vec4 outColor;
void main() {
  vec3 N = normalize(n);
  vec3 E = localViewer ? normalize(-p) : vec3(0.0, 0.0, 1.0);
  vec3 c = material.emission.rgb + material.ambient.rgb * globalAmbient.rgb;
  for (int i = 0; i < 8; ++i) {
    if (i >= numLights) break;
    vec4 lp = lights[i].position;
    vec3 L = lp.w == 0.0 ? normalize(lp.xyz) : normalize(lp.xyz / lp.w - p);
    float d = lp.w == 0.0 ? 0.0 : distance(lp.xyz / lp.w, p);
    float a = lp.w == 0.0 ? 1.0 : 1.0 / (lights[i].constantAttenuation + d * lights[i].linearAttenuation + d * d * lights[i].quadraticAttenuation);
    float sp = 1.0;
    if (lights[i].spotCutoff < 180.0) {
      float cs = dot(normalize(lights[i].spotDirection), -L);
      sp = cs >= cos(radians(lights[i].spotCutoff)) ? pow(max(cs, 0.0), lights[i].spotExponent) : 0.0;
    }
    float nl = dot(N, L);
    vec3 t = material.ambient.rgb * lights[i].ambient.rgb + max(nl, 0.0) * material.diffuse.rgb * lights[i].diffuse.rgb;
    if (nl > 0.0) {
      vec3 H = normalize(L + E);
      t += pow(max(dot(N, H), 0.0), 4.0 * material.shininess) * material.specular.rgb * lights[i].specular.rgb;
    }
    c += a * sp * t;
  }
  outColor = vec4(min(c, vec3(1.0)), material.diffuse.a);
}
