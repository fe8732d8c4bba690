#version 400 core
// Phongovo stínování: vrcholový shader (komentáøe uložené ve Windows-1250)

struct LightInfo {
	vec4 position;		// pozice svìtla v prostoru oka, w = 0 smìrové svìtlo
	vec4 ambient;
	vec4 diffuse;
	vec4 specular;
};

layout(location = 0) in vec3 VertexPosition;
layout(location = 1) in vec3 VertexNormal;
layout(location = 2) in vec3 VertexTex;	// texturovací souøadnice (u, v, w)

uniform mat4 PMatrix;		// projekèní matice
uniform mat4 MVMatrix;		// modelová a pohledová matice
uniform mat3 NormalMatrix;	// inverzní transponovaná k MVMatrix

uniform LightInfo light;

out vec4 ecPosition;
out vec3 ecLightDir;
out vec3 ecNormal;
out vec3 ecViewDir;
out vec3 texCoord;

void main()
{
	ecPosition = MVMatrix * vec4(VertexPosition, 1.0);
	// smìrové svìtlo nemá pozici, jen smìr ke svìtlu
	ecLightDir = light.position.w == 0.0 ? light.position.xyz : light.position.xyz / light.position.w - ecPosition.xyz;
	ecNormal = NormalMatrix * VertexNormal;
	ecViewDir = -ecPosition.xyz;	// kamera je v poèátku
	texCoord = VertexTex;
	gl_Position = PMatrix * ecPosition;
}
