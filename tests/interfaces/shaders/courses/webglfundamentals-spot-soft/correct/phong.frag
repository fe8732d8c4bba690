precision mediump float;

// A spot that fades between two limits, both cosines of half angles ("dot space"): fully
// lit inside the inner limit, dark outside the outer one, a smoothstep between them.
varying vec3 v_normal;
varying vec3 v_surfaceToLight;
varying vec3 v_surfaceToView;

uniform vec3 u_lightColor;
uniform vec3 u_lightDirection;
uniform float u_innerLimit;
uniform float u_outerLimit;
uniform vec3 u_color;
uniform vec3 u_specularColor;
uniform float u_shininess;

void main() {
  vec3 normal = normalize(v_normal);
  vec3 surfaceToLightDirection = normalize(v_surfaceToLight);
  vec3 surfaceToViewDirection = normalize(v_surfaceToView);
  vec3 halfVector = normalize(surfaceToLightDirection + surfaceToViewDirection);

  float dotFromDirection = dot(surfaceToLightDirection, -normalize(u_lightDirection));
  float inLight = smoothstep(u_outerLimit, u_innerLimit, dotFromDirection);
  float nDotL = dot(normal, surfaceToLightDirection);
  float light = inLight * max(nDotL, 0.0);
  float specular = nDotL > 0.0 ? inLight * pow(max(dot(normal, halfVector), 0.0), u_shininess) : 0.0;

  gl_FragColor = vec4(clamp(u_color * u_lightColor * light + u_specularColor * u_lightColor * specular, 0.0, 1.0), 1.0);
}
