// colour.glsl (style b: terse, everything inline)
float luminance(vec3 c) { return 0.299 * c.r + 0.587 * c.g + 0.114 * c.b; }

vec3 rgb_to_cmy(vec3 c) { return 1.0 - c; }

vec4 rgb_to_cmyk(vec3 c) {
    vec3 m = 1.0 - c;
    float k = min(min(m.x, m.y), m.z);
    float d = 1.0 - k;
    return d > 0.0 ? vec4((m - k) / d, k) : vec4(0, 0, 0, 1);
}

vec3 rgb_to_hls(vec3 c) {
    float mx = max(max(c.r, c.g), c.b), mn = min(min(c.r, c.g), c.b);
    float L = 0.5 * (mx + mn), d = mx - mn;
    if (d == 0.0) return vec3(0.0, L, 0.0);
    float S = L <= 0.5 ? d / (mx + mn) : d / (2.0 - mx + mn);
    float H = c.r == mx ? (c.g - c.b) / d : c.g == mx ? 2.0 + (c.b - c.r) / d : 4.0 + (c.r - c.g) / d;
    H = 60.0 * H;
    if (H < 0.0) H += 360.0;
    return vec3(H, L, S);
}

float v_(float a, float b, float h) {
    h = mod(h, 360.0);
    return h < 60.0 ? a + (b - a) * h / 60.0 : h < 180.0 ? b : h < 240.0 ? a + (b - a) * (240.0 - h) / 60.0 : a;
}

vec3 hls_to_rgb(vec3 hls) {
    float H = mod(hls.x, 360.0), L = hls.y, S = hls.z;
    float b = L <= 0.5 ? L * (1.0 + S) : L + S - L * S;
    float a = 2.0 * L - b;
    return S == 0.0 ? vec3(L) : vec3(v_(a, b, H + 120.0), v_(a, b, H), v_(a, b, H - 120.0));
}

vec3 srgb_to_linear(vec3 c) {
    vec3 lo = c / 12.92, hi = pow((c + 0.055) / 1.055, vec3(2.4));
    return mix(hi, lo, vec3(lessThanEqual(c, vec3(0.04045))));
}

vec3 linear_to_srgb(vec3 c) {
    vec3 lo = 12.92 * c, hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
    return mix(hi, lo, vec3(lessThanEqual(c, vec3(0.0031308))));
}

vec3 linear_rgb_to_xyz(vec3 c) {
    return vec3(dot(vec3(0.4124, 0.3576, 0.1805), c),
                dot(vec3(0.2126, 0.7152, 0.0722), c),
                dot(vec3(0.0193, 0.1192, 0.9505), c));
}

vec3 xyz_to_xyY(vec3 v) {
    float s = v.x + v.y + v.z;
    return s > 0.0 ? vec3(v.x / s, v.y / s, v.y) : vec3(0.3127, 0.3290, 0.0);
}
