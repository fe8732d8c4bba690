// A worked answer to the colour-models lab (one of many correct ways to write it).
// Function definitions only: glgrade's test shaders include this file.

float luminance(vec3 rgb) {
    return dot(rgb, vec3(0.299, 0.587, 0.114));
}

vec3 rgb_to_cmy(vec3 rgb) {
    return vec3(1.0) - rgb;
}

vec4 rgb_to_cmyk(vec3 rgb) {
    vec3 cmy = rgb_to_cmy(rgb);
    float k = min(cmy.x, min(cmy.y, cmy.z));
    if (k >= 1.0)
        return vec4(0.0, 0.0, 0.0, 1.0);  // black: no ink but K, and no division by zero
    return vec4((cmy - vec3(k)) / (1.0 - k), k);
}

vec3 rgb_to_hls(vec3 rgb) {
    float hi = max(rgb.r, max(rgb.g, rgb.b));
    float lo = min(rgb.r, min(rgb.g, rgb.b));
    float lightness = 0.5 * (hi + lo);
    float spread = hi - lo;
    if (spread <= 0.0)
        return vec3(0.0, lightness, 0.0);  // a grey: no hue, no saturation
    float saturation = lightness <= 0.5 ? spread / (hi + lo) : spread / (2.0 - hi - lo);
    float sixths;  // the hue in sixths of a turn, from the channel that is largest
    if (hi == rgb.r)
        sixths = (rgb.g - rgb.b) / spread;
    else if (hi == rgb.g)
        sixths = 2.0 + (rgb.b - rgb.r) / spread;
    else
        sixths = 4.0 + (rgb.r - rgb.g) / spread;
    float degrees_ = mod(60.0 * sixths, 360.0);
    return vec3(degrees_, lightness, saturation);
}

// One channel of HLS -> RGB: the hue (in turns) picks where on the ramp between m1 and m2 it is.
float hls_channel(float m1, float m2, float turns) {
    float t = fract(turns);
    if (t < 1.0 / 6.0)
        return m1 + (m2 - m1) * 6.0 * t;
    if (t < 0.5)
        return m2;
    if (t < 2.0 / 3.0)
        return m1 + (m2 - m1) * (2.0 / 3.0 - t) * 6.0;
    return m1;
}

vec3 hls_to_rgb(vec3 hls) {
    float l = hls.y, s = hls.z;
    if (s <= 0.0)
        return vec3(l);
    float m2 = l <= 0.5 ? l * (1.0 + s) : l + s - l * s;
    float m1 = 2.0 * l - m2;
    float turns = hls.x / 360.0;
    return vec3(hls_channel(m1, m2, turns + 1.0 / 3.0),
                hls_channel(m1, m2, turns),
                hls_channel(m1, m2, turns - 1.0 / 3.0));
}

vec3 srgb_to_linear(vec3 c) {
    vec3 low = c / 12.92;
    vec3 high = pow((c + 0.055) / 1.055, vec3(2.4));
    return mix(low, high, greaterThan(c, vec3(0.04045)));
}

vec3 linear_to_srgb(vec3 c) {
    vec3 low = 12.92 * c;
    vec3 high = 1.055 * pow(max(c, vec3(0.0)), vec3(1.0 / 2.4)) - 0.055;
    return mix(low, high, greaterThan(c, vec3(0.0031308)));
}

vec3 linear_rgb_to_xyz(vec3 rgb) {
    // The sRGB primaries and D65 white (IEC 61966-2-1); GLSL matrices are filled by columns.
    mat3 toXYZ = mat3(0.4124, 0.2126, 0.0193,
                      0.3576, 0.7152, 0.1192,
                      0.1805, 0.0722, 0.9505);
    return toXYZ * rgb;
}

vec3 xyz_to_xyY(vec3 XYZ) {
    float total = XYZ.x + XYZ.y + XYZ.z;
    if (total <= 0.0)
        return vec3(0.3127, 0.3290, 0.0);  // black: the course's convention, D65's chromaticity
    return vec3(XYZ.x / total, XYZ.y / total, XYZ.y);
}
