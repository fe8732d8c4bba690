uniform vec3 UaColor;
uniform vec3 UdColor;
uniform vec3 UsColor;
uniform float Ushine;
uniform int uShadeModel;
uniform vec3 uLightPos;
uniform vec3 cam_pos;

varying vec3 vNormal;
varying vec3 vPos;

void main()
{
	vec3 normal_fin = normalize(vNormal);
	vec3 light_dir = normalize(uLightPos - vPos);
	vec3 view_dir = normalize(cam_pos - vPos);
	float lambert = dot(normal_fin, light_dir);
	vec3 diffuse = UdColor * max(lambert, 0.0);
	float temp = lambert > 0.0 ? pow(max(dot(normal_fin, normalize(view_dir + light_dir)), 0.0), Ushine) : 0.0;
	vec3 specular = UsColor * temp;
	vec3 colour = uShadeModel == 2 ? UaColor + diffuse + specular : vec3(1.0, 0.0, 1.0);
	gl_FragColor = vec4(clamp(colour, 0.0, 1.0), 1.0);
}
