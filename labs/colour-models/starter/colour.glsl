// colour.glsl - the colour-models lab.  Replace every placeholder body.
//
// Function definitions only: no #version line and no main(); the grader's own
// test shaders include this file.  Colours are in [0, 1]; hues in degrees.
// See README.md for what each function must return.

// Rec. 601 luma: 0.299 R + 0.587 G + 0.114 B (the lecture's weights).
float luminance(vec3 rgb) {
    return 0.0; // TODO
}

// CMY = 1 - RGB.
vec3 rgb_to_cmy(vec3 rgb) {
    return vec3(0.0); // TODO
}

// K = min(C, M, Y); (C-K)/(1-K), (M-K)/(1-K), (Y-K)/(1-K), K.
// Black must give (0, 0, 0, 1): do not divide by zero.
vec4 rgb_to_cmyk(vec3 rgb) {
    return vec4(0.0); // TODO
}

// (H, L, S) with H in degrees, [0, 360); greys have S = 0 (and H = 0).
vec3 rgb_to_hls(vec3 rgb) {
    return vec3(0.0); // TODO
}

// The inverse; H in degrees, any real value (wrap it into [0, 360)).
vec3 hls_to_rgb(vec3 hls) {
    return vec3(0.0); // TODO
}

// Encoded sRGB -> linear: the piecewise curve (c / 12.92 up to 0.04045).
vec3 srgb_to_linear(vec3 c) {
    return c; // TODO
}

// Linear -> encoded sRGB: the piecewise curve (12.92 c up to 0.0031308).
vec3 linear_to_srgb(vec3 c) {
    return c; // TODO
}

// Linear sRGB (D65) -> CIE XYZ; white must give Y = 1.
vec3 linear_rgb_to_xyz(vec3 rgb) {
    return vec3(0.0); // TODO
}

// CIE XYZ -> xyY; black (X + Y + Z = 0) gives (0.3127, 0.3290, 0).
vec3 xyz_to_xyY(vec3 XYZ) {
    return vec3(0.0); // TODO
}
