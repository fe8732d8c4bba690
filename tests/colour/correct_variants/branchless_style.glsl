// A correct alternative solution in the branchless GPU style found in shader
// tutorials: hue via the RGB -> HCV trick (Sam Hocevar, Ian Taylor) with an
// epsilon, HLS -> RGB by clamped triangle waves, sRGB with mix/step, the
// EasyRGB CMYK formula, and the matrix typed as rows and transposed.

const float EPSILON = 1e-10;

float luminance(vec3 rgb) {
    return rgb.r * 0.299 + rgb.g * 0.587 + rgb.b * 0.114;
}

vec3 rgb_to_cmy(vec3 rgb) {
    return vec3(1.0, 1.0, 1.0) - rgb.rgb;
}

vec4 rgb_to_cmyk(vec3 rgb) {
    float k = 1.0 - max(max(rgb.r, rgb.g), rgb.b);
    if (k == 1.0) return vec4(0.0, 0.0, 0.0, 1.0);
    return vec4((1.0 - rgb - k) / (1.0 - k), k);
}

vec3 rgb_to_hcv(vec3 rgb) {
    vec4 p = (rgb.g < rgb.b) ? vec4(rgb.bg, -1.0, 2.0 / 3.0) : vec4(rgb.gb, 0.0, -1.0 / 3.0);
    vec4 q = (rgb.r < p.x) ? vec4(p.xyw, rgb.r) : vec4(rgb.r, p.yzx);
    float c = q.x - min(q.w, q.y);
    float h = abs((q.w - q.y) / (6.0 * c + EPSILON) + q.z);
    return vec3(h, c, q.x);
}

vec3 rgb_to_hls(vec3 rgb) {
    vec3 hcv = rgb_to_hcv(rgb);
    float l = hcv.z - hcv.y * 0.5;
    // Not "/ (1.0 - abs(...) + EPSILON)": Mesa folds 1.0 + 1e-10 into 1.0 and
    // black and white then give 0/0 = NaN.
    float s = hcv.y / max(1.0 - abs(l * 2.0 - 1.0), EPSILON);
    float h = hcv.y > 0.0 ? fract(hcv.x) * 360.0 : 0.0;
    return vec3(h, l, s);
}

vec3 hue_to_rgb(float h) {
    float r = abs(h * 6.0 - 3.0) - 1.0;
    float g = 2.0 - abs(h * 6.0 - 2.0);
    float b = 2.0 - abs(h * 6.0 - 4.0);
    return clamp(vec3(r, g, b), 0.0, 1.0);
}

vec3 hls_to_rgb(vec3 hls) {
    vec3 rgb = hue_to_rgb(fract(hls.x / 360.0));
    float c = (1.0 - abs(2.0 * hls.y - 1.0)) * hls.z;
    return (rgb - 0.5) * c + hls.y;
}

vec3 srgb_to_linear(vec3 c) {
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c));
}

vec3 linear_to_srgb(vec3 c) {
    return mix(c * 12.92, 1.055 * pow(c, vec3(0.41666667)) - 0.055, step(vec3(0.0031308), c));
}

vec3 linear_rgb_to_xyz(vec3 rgb) {
    mat3 rows = mat3(0.4124, 0.3576, 0.1805,
                     0.2126, 0.7152, 0.0722,
                     0.0193, 0.1192, 0.9505);
    return transpose(rows) * rgb;
}

vec3 xyz_to_xyY(vec3 XYZ) {
    float sum = XYZ.x + XYZ.y + XYZ.z;
    return sum > 0.0 ? vec3(XYZ.x / sum, XYZ.y / sum, XYZ.y) : vec3(0.3127, 0.3290, 0.0);
}
