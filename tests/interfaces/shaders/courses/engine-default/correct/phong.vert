// default vertex program
#version 110

attribute vec3 a_position;
attribute vec3 a_normal;

uniform mat4 u_modelViewMatrix;
uniform mat4 u_projectionMatrix;
uniform mat3 u_normalMatrix;

varying vec3 io_normal;
varying vec3 io_eyeVec;
varying vec3 io_vertex;

void main()
{
	vec4 p = u_modelViewMatrix * vec4(a_position, 1.0);
	io_vertex = p.xyz;
	io_eyeVec = -p.xyz;
	io_normal = u_normalMatrix * a_normal;
	gl_Position = u_projectionMatrix * p;
}
