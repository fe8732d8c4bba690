# version 120

varying vec4 color;
varying vec3 mynormal;
varying vec4 myvertex;

const int numLights = 10;
uniform bool enablelighting;
uniform vec4 lightposn[numLights];
uniform vec4 lightcolor[numLights];
uniform int numused;

uniform vec4 ambient;
uniform vec4 diffuse;
uniform vec4 specular;
uniform vec4 emission;
uniform float shininess;

vec4 shade(vec3 direction, vec4 lightcol, vec3 normal, vec3 halfvec)
{
    float nDotL = dot(normal, direction);
    vec4 lambert = diffuse * lightcol * max(nDotL, 0.0);
    float nDotH = dot(normal, halfvec);
    vec4 blinn = nDotL > 0.0 ? specular * lightcol * pow(max(nDotH, 0.0), shininess) : vec4(0.0);
    return lambert + blinn;
}

void main (void)
{
    if (!enablelighting) {
        gl_FragColor = color;
        return;
    }
    vec4 p = gl_ModelViewMatrix * myvertex;
    vec3 mypos = p.xyz / p.w;
    vec3 eyedirn = normalize(-mypos);
    vec3 normal = normalize(gl_NormalMatrix * mynormal);
    vec4 finalcolor = ambient + emission;
    for (int i = 0; i < numLights; i++) {
        if (i >= 1) break;
        vec3 direction = lightposn[i].w == 0.0 ? normalize(lightposn[i].xyz)
                                               : normalize(lightposn[i].xyz / lightposn[i].w - mypos);
        finalcolor += shade(direction, lightcolor[i], normal, normalize(direction + eyedirn));
    }
    gl_FragColor = vec4(clamp(finalcolor.rgb, 0.0, 1.0), diffuse.a);
}
