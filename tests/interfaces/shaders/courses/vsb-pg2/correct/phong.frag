#version 400 core
/* Phongùv osvìtlovací model s Blinnovým polovièním vektorem.
   Textura násobí materiál; bez textury je bílá. */

struct MaterialInfo {
	vec4 ambient;
	vec4 diffuse;
	vec4 specular;
	float shininess;
	int hasDiffuseTexture;	// 1: násobit texturou
};

struct LightInfo {
	vec4 position;
	vec4 ambient;
	vec4 diffuse;
	vec4 specular;
};

uniform LightInfo light;
uniform MaterialInfo material;
uniform sampler2D diffuseTexture;

in vec4 ecPosition;
in vec3 ecLightDir;
in vec3 ecNormal;
in vec3 ecViewDir;
in vec3 texCoord;

out vec4 FragColor;

void main()
{
	vec3 n = normalize(ecNormal);
	vec3 l = normalize(ecLightDir);
	vec3 v = normalize(ecViewDir);
	vec3 h = normalize(l + v);	// polovièní vektor
	float nl = dot(n, l);
	vec4 kd = material.diffuse;
	if (material.hasDiffuseTexture == 1)
		kd *= texture(diffuseTexture, texCoord.xy);
	vec3 ambient = material.ambient.rgb * light.ambient.rgb;
	vec3 diffuse = max(nl, 0.0) * kd.rgb * light.diffuse.rgb;
	vec3 specular = nl > 0.0 ? pow(max(dot(n, h), 0.0), material.shininess) * material.specular.rgb * light.specular.rgb : vec3(0.0);
	FragColor = vec4(clamp(ambient + diffuse + specular, 0.0, 1.0), material.diffuse.a);	// žádné další oøezání
}
