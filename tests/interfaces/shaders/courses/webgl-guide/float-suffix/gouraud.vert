// 1.0f in a comment is no number.
attribute vec4 a_Position;
attribute vec4 a_Normal;
attribute vec4 a_Color;        // the mesh's own colour, multiplied into the material

uniform mat4 u_MvpMatrix;
uniform mat4 u_ModelMatrix;
uniform mat4 u_NormalMatrix;   // inverse transpose of the model matrix
uniform vec3 u_LightColor;
uniform vec3 u_LightPosition;  // world space
uniform vec3 u_AmbientLight;
uniform vec3 u_EyePosition;
uniform vec3 u_Ka;
uniform vec3 u_Kd;
uniform vec3 u_Ks;
uniform float u_Shininess;

varying vec4 v_Color;

void main() {
    gl_Position = u_MvpMatrix * a_Position;
    vec3 normal = normalize(vec3(u_NormalMatrix * a_Normal));
    vec3 position = vec3(u_ModelMatrix * a_Position);
    vec3 lightDirection = normalize(u_LightPosition - position);
    vec3 eyeDirection = normalize(u_EyePosition - position);
    float nDotL = dot(lightDirection, normal);
    vec3 halfway = normalize(lightDirection + eyeDirection);
    vec3 ambient = u_AmbientLight * u_Ka;
    vec3 diffuse = u_LightColor * u_Kd * max(nDotL, 0.0f);
    vec3 specular = nDotL > 0.0 ? u_LightColor * u_Ks * pow(max(dot(normal, halfway), 0.0), u_Shininess) : vec3(0.0);
    v_Color = vec4(clamp(a_Color.rgb * (ambient + diffuse + specular), 0.0f, 1.0f), a_Color.a);
}
