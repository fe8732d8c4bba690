// A correct alternative solution, written after Python's colorsys: hue handled
// as a fraction of a turn inside, exp2/log2 instead of pow, the matrix derived
// from the sRGB primaries with more digits, written row by row.

float luminance(vec3 rgb) {
    return 0.299 * rgb.r + 0.587 * rgb.g + 0.114 * rgb.b;
}

vec3 rgb_to_cmy(vec3 rgb) {
    return vec3(1.0 - rgb.r, 1.0 - rgb.g, 1.0 - rgb.b);
}

vec4 rgb_to_cmyk(vec3 rgb) {
    vec3 cmy = rgb_to_cmy(rgb);
    float k = min(min(cmy.x, cmy.y), cmy.z);
    if (1.0 - k < 1e-6) return vec4(0.0, 0.0, 0.0, 1.0);
    float inv = 1.0 / (1.0 - k);
    return vec4((cmy.x - k) * inv, (cmy.y - k) * inv, (cmy.z - k) * inv, k);
}

vec3 rgb_to_hls(vec3 c) {
    float maxc = max(max(c.r, c.g), c.b);
    float minc = min(min(c.r, c.g), c.b);
    float sumc = maxc + minc;
    float rangec = maxc - minc;
    float l = sumc / 2.0;
    if (minc == maxc) return vec3(0.0, l, 0.0);
    float s = l <= 0.5 ? rangec / sumc : rangec / (2.0 - maxc - minc);
    float rc = (maxc - c.r) / rangec;
    float gc = (maxc - c.g) / rangec;
    float bc = (maxc - c.b) / rangec;
    float h;
    if (c.r == maxc) h = bc - gc;
    else if (c.g == maxc) h = 2.0 + rc - bc;
    else h = 4.0 + gc - rc;
    h = fract(h / 6.0);
    return vec3(h * 360.0, l, s);
}

float _v(float m1, float m2, float hue) {
    hue = fract(hue);
    if (hue < 1.0 / 6.0) return m1 + (m2 - m1) * hue * 6.0;
    if (hue < 0.5) return m2;
    if (hue < 2.0 / 3.0) return m1 + (m2 - m1) * (2.0 / 3.0 - hue) * 6.0;
    return m1;
}

vec3 hls_to_rgb(vec3 hls) {
    float h = hls.x / 360.0;
    float l = hls.y, s = hls.z;
    if (s == 0.0) return vec3(l, l, l);
    float m2 = l <= 0.5 ? l * (1.0 + s) : l + s - l * s;
    float m1 = 2.0 * l - m2;
    return vec3(_v(m1, m2, h + 1.0 / 3.0), _v(m1, m2, h), _v(m1, m2, h - 1.0 / 3.0));
}

float decode1(float v) {
    if (v <= 0.04045) return v / 12.92;
    return exp2(2.4 * log2((v + 0.055) / 1.055));
}

float encode1(float v) {
    if (v <= 0.0031308) return 12.92 * v;
    return 1.055 * exp2(log2(v) / 2.4) - 0.055;
}

vec3 srgb_to_linear(vec3 c) {
    return vec3(decode1(c.r), decode1(c.g), decode1(c.b));
}

vec3 linear_to_srgb(vec3 c) {
    return vec3(encode1(c.r), encode1(c.g), encode1(c.b));
}

vec3 linear_rgb_to_xyz(vec3 rgb) {
    // rows of the matrix (row vector times matrix = matrix times column vector)
    mat3 m = mat3(0.4123908, 0.3575843, 0.1804808,
                  0.2126390, 0.7151687, 0.0721923,
                  0.0193308, 0.1191948, 0.9505322);
    return rgb * m;
}

vec3 xyz_to_xyY(vec3 XYZ) {
    float sum = XYZ.x + XYZ.y + XYZ.z;
    if (sum < 1e-10) return vec3(0.3127, 0.3290, 0.0);
    float inv = 1.0 / sum;
    return vec3(XYZ.x * inv, XYZ.y * inv, XYZ.y);
}
