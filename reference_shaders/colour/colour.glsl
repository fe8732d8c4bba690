// Reference solution of the colour-models lab (labs/colour-models/README.md).
// Function definitions only: the grader's test shaders include this file after
// their #version line.  The mistake catalogue (mutants.toml) patches these lines,
// so keep its `find` strings in step when editing.

// Luma with the Rec. 601 weights, as in the lecture.
float luminance(vec3 rgb) {
    return dot(rgb, vec3(0.299, 0.587, 0.114));
}

vec3 rgb_to_cmy(vec3 rgb) {
    return vec3(1.0) - rgb;
}

vec4 rgb_to_cmyk(vec3 rgb) {
    vec3 cmy = vec3(1.0) - rgb;
    float k = min(cmy.x, min(cmy.y, cmy.z));
    if (k >= 1.0) return vec4(0.0, 0.0, 0.0, 1.0); // black: (C-K)/(1-K) would be 0/0
    return vec4((cmy - vec3(k)) / (1.0 - k), k);
}

// Foley - van Dam HLS, hue in degrees [0, 360).
vec3 rgb_to_hls(vec3 rgb) {
    float mx = max(rgb.r, max(rgb.g, rgb.b));
    float mn = min(rgb.r, min(rgb.g, rgb.b));
    float l = (mx + mn) / 2.0;
    float d = mx - mn;
    if (d == 0.0) return vec3(0.0, l, 0.0); // grey: no hue, no saturation
    float s = (l <= 0.5) ? d / (mx + mn) : d / (2.0 - mx - mn);
    float h;
    if (rgb.r == mx) {
        h = (rgb.g - rgb.b) / d;       // between yellow and magenta
    } else if (rgb.g == mx) {
        h = 2.0 + (rgb.b - rgb.r) / d; // between cyan and yellow
    } else {
        h = 4.0 + (rgb.r - rgb.g) / d; // between magenta and cyan
    }
    h = h * 60.0;
    if (h < 0.0) h = h + 360.0;
    return vec3(h, l, s);
}

float hls_value(float n1, float n2, float hue) {
    if (hue >= 360.0) hue -= 360.0;
    if (hue < 0.0) hue += 360.0;
    if (hue < 60.0) return n1 + (n2 - n1) * hue / 60.0;
    if (hue < 180.0) return n2;
    if (hue < 240.0) return n1 + (n2 - n1) * (240.0 - hue) / 60.0;
    return n1;
}

vec3 hls_to_rgb(vec3 hls) {
    float h = mod(hls.x, 360.0); // any real hue into [0, 360)
    float l = hls.y;
    float s = hls.z;
    if (s == 0.0) return vec3(l);
    float m2 = (l <= 0.5) ? l * (1.0 + s) : l + s - l * s;
    float m1 = 2.0 * l - m2;
    return vec3(hls_value(m1, m2, h + 120.0), hls_value(m1, m2, h), hls_value(m1, m2, h - 120.0));
}

// The piecewise sRGB transfer functions (IEC 61966-2-1).
vec3 srgb_to_linear(vec3 c) {
    vec3 lo = c / 12.92;
    vec3 hi = pow((c + 0.055) / 1.055, vec3(2.4));
    return mix(hi, lo, lessThanEqual(c, vec3(0.04045)));
}

vec3 linear_to_srgb(vec3 c) {
    vec3 lo = c * 12.92;
    vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
    return mix(hi, lo, lessThanEqual(c, vec3(0.0031308)));
}

// Linear sRGB (D65) to CIE XYZ; the columns are the XYZ of the red, green and
// blue primaries (IEC 61966-2-1), so white maps to Y = 1.
const mat3 SRGB_TO_XYZ = mat3(
    0.4124, 0.2126, 0.0193,
    0.3576, 0.7152, 0.1192,
    0.1805, 0.0722, 0.9505);

vec3 linear_rgb_to_xyz(vec3 rgb) {
    return SRGB_TO_XYZ * rgb;
}

vec3 xyz_to_xyY(vec3 XYZ) {
    float sum = XYZ.x + XYZ.y + XYZ.z;
    if (sum == 0.0) return vec3(0.3127, 0.3290, 0.0); // black: the D65 white point
    return vec3(XYZ.x / sum, XYZ.y / sum, XYZ.y);
}
