// default fragment program: one point or spot light
#version 110

varying vec3 io_normal;
varying vec3 io_eyeVec;
varying vec3 io_vertex;

uniform vec4 u_ambient;		// light ambient x material ambient
uniform vec4 u_diffuse;		// light diffuse x material diffuse
uniform vec4 u_specular;	// light specular x material specular
uniform float u_shininess;

uniform vec4 u_lightPos;	// always a point: w is not read
uniform vec3 u_lightDir;
uniform float u_lightCosCutOff;
uniform float u_lightExponent;
uniform vec3 u_lightAtt;	// constant, linear, quadratic

void main()
{
	vec3 lightToVertex = u_lightPos.xyz - io_vertex;
	vec3 lightVec = normalize(lightToVertex);
	vec3 normal = normalize(io_normal);
	float dist = length(lightToVertex);
	float attenuation = 1.0 / (u_lightAtt[0] + u_lightAtt[1] * dist + u_lightAtt[2] * dist * dist);

	float spot = 1.0;
	if (u_lightCosCutOff > -1.0)
	{
		float DdotL = dot(-lightVec, normalize(u_lightDir));
		spot = DdotL < u_lightCosCutOff ? 0.0 : pow(max(DdotL, 0.0), u_lightExponent);
	}

	float NdotL = dot(normal, lightVec);
	vec4 finalColor = vec4(0.0);
	finalColor += max(NdotL, 0.0) * u_diffuse;
	if (NdotL > 0.0)
	{
		vec3 halfVec = normalize(lightVec + normalize(io_eyeVec));
		finalColor += pow(max(dot(normal, halfVec), 0.0), u_shininess) * u_specular;
	}
	// the ambient outside the attenuation and the cone, as the engine's own program has it
	gl_FragColor = vec4(clamp(u_ambient.rgb + attenuation * spot * finalColor.rgb, 0.0, 1.0), u_diffuse.a);
}
