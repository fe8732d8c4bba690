#version 330 core
uniform vec3 MatAmb;
uniform vec3 MatDif;
uniform vec3 MatSpec;
uniform float shine;
uniform vec3 sunDir;
in vec3 fragNor;
in vec3 fragWorld;
in vec3 viewDir;
out vec4 color;

void main(){
   vec3 n = normalize(fragNor);
   vec3 normLight = normalize(-sunDir);
   float ambient = .2;
   float lambert = dot(normLight, n);
   vec3 diffShade = MatDif * max(0.0, lambert);
   vec3 ambShade = ambient * MatAmb;
   vec3 halfway = normalize(normLight + normalize(viewDir));
   vec3 specShade = lambert > 0.0 ? pow(max(0.0, dot(n, halfway)), shine) * MatSpec : vec3(0.0);
   color = vec4(clamp(ambShade + diffShade + specShade, 0.0, 1.0), 1.0);
}
