precision mediump float;

struct Material {
  vec4 ambient;
  vec4 diffuse;
  vec4 specular;
  vec4 emission;
  float shininess;
};

struct Light {
  vec4 ambient;
  vec4 diffuse;
  vec4 specular;
};

uniform Material u_material;
uniform Light u_light;

varying vec3 v_normalVec;
varying vec3 v_eyeVec;
varying vec3 v_lightVec;

vec4 blinnPhong(Light light, Material material, vec3 lightVec, vec3 normalVec, vec3 eyeVec) {
  lightVec = normalize(lightVec);
  normalVec = normalize(normalVec);
  eyeVec = normalize(eyeVec);
  float diffuse = max(dot(normalVec, lightVec), 0.0);
  vec3 reflectVec = reflect(-lightVec, normalVec);
  float spec = dot(normalVec, lightVec) > 0.0 ? pow(max(dot(reflectVec, eyeVec), 0.0), material.shininess) : 0.0;
  vec4 c = light.ambient * material.ambient + diffuse * light.diffuse * material.diffuse
         + spec * light.specular * material.specular + material.emission;
  return vec4(clamp(c.rgb, 0.0, 1.0), material.diffuse.a);
}

void main() {
  gl_FragColor = blinnPhong(u_light, u_material, v_lightVec, v_normalVec, v_eyeVec);
}
