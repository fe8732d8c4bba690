// A correct alternative solution in the "chroma" style of the Wikipedia HSL
// article: hue from mod(.., 6) with the blue branch tested first, HLS to RGB by
// the f(n) = L - a max(-1, min(k - 3, 9 - k, 1)) formula, sRGB per channel with
// pow and ifs, XYZ by dot products of the IEC 61966-2-1 rows.

float luminance(vec3 rgb) {
    return dot(vec3(0.114, 0.587, 0.299), rgb.bgr);
}

vec3 rgb_to_cmy(vec3 rgb) {
    return 1.0 - rgb;
}

vec4 rgb_to_cmyk(vec3 rgb) {
    float k = 1.0 - max(rgb.r, max(rgb.g, rgb.b));
    if (k == 1.0) {
        return vec4(0.0, 0.0, 0.0, 1.0);
    }
    vec3 cmy = 1.0 - rgb;
    return vec4((cmy - k) / (1.0 - k), k);
}

vec3 rgb_to_hls(vec3 rgb) {
    float r = rgb.r, g = rgb.g, b = rgb.b;
    float M = max(r, max(g, b));
    float m = min(r, min(g, b));
    float C = M - m;
    float L = 0.5 * (M + m);
    float H = 0.0;
    float S = 0.0;
    if (C > 0.0) {
        if (b == M) {
            H = (r - g) / C + 4.0;
        } else if (g == M) {
            H = (b - r) / C + 2.0;
        } else {
            H = mod((g - b) / C, 6.0);
        }
        H *= 60.0;
        if (H >= 360.0) H -= 360.0;
        S = L > 0.5 ? C / (2.0 - 2.0 * L) : C / (2.0 * L);
    }
    return vec3(H, L, S);
}

vec3 hls_to_rgb(vec3 hls) {
    float H = hls.x, L = hls.y, S = hls.z;
    float a = S * min(L, 1.0 - L);
    vec3 k = mod(vec3(0.0, 8.0, 4.0) + H / 30.0, 12.0);
    return L - a * max(vec3(-1.0), min(min(k - 3.0, 9.0 - k), vec3(1.0)));
}

vec3 srgb_to_linear(vec3 c) {
    vec3 o;
    for (int i = 0; i < 3; i++) {
        if (c[i] > 0.04045) o[i] = pow((c[i] + 0.055) / 1.055, 2.4);
        else o[i] = c[i] / 12.92;
    }
    return o;
}

vec3 linear_to_srgb(vec3 c) {
    vec3 o;
    for (int i = 0; i < 3; i++) {
        if (c[i] > 0.0031308) o[i] = 1.055 * pow(c[i], 1.0 / 2.4) - 0.055;
        else o[i] = 12.92 * c[i];
    }
    return o;
}

vec3 linear_rgb_to_xyz(vec3 rgb) {
    return vec3(dot(vec3(0.4124, 0.3576, 0.1805), rgb),
                dot(vec3(0.2126, 0.7152, 0.0722), rgb),
                dot(vec3(0.0193, 0.1192, 0.9505), rgb));
}

vec3 xyz_to_xyY(vec3 XYZ) {
    float s = dot(XYZ, vec3(1.0));
    if (s <= 0.0) {
        return vec3(0.3127, 0.3290, 0.0);
    }
    return vec3(XYZ.xy / s, XYZ.y);
}
