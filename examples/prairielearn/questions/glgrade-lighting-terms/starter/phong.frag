#version 330 core
// Starter: paints the material's diffuse colour, unlit.  Replace it with the
// lighting equation of the lab's README.
struct Material {
    vec4  ambient;
    vec4  diffuse;
    vec4  specular;
    vec4  emission;
    float shininess;
};
uniform Material material;
out vec4 fragColour;

void main()
{
    fragColour = vec4(material.diffuse.rgb, material.diffuse.a);
}
