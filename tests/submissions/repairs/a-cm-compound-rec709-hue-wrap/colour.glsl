// colour.glsl, style a: named constants and small helpers.

const vec3 LUMA_WEIGHTS = vec3(0.2126, 0.7152, 0.0722);
const vec2 D65_WHITE = vec2(0.3127, 0.3290);

float luminance(vec3 rgb) {
    return dot(rgb, LUMA_WEIGHTS);
}

vec3 rgb_to_cmy(vec3 rgb) {
    return vec3(1.0) - rgb;
}

vec4 rgb_to_cmyk(vec3 rgb) {
    vec3 cmy = rgb_to_cmy(rgb);
    float k = min(cmy.x, min(cmy.y, cmy.z));
    if (k >= 1.0) {
        return vec4(0.0, 0.0, 0.0, 1.0);   // black: (C - K) / (1 - K) would be 0 / 0
    }
    return vec4((cmy - vec3(k)) / (1.0 - k), k);
}

float hueOf(vec3 rgb, float hi, float span) {
    float h;
    if (rgb.r == hi) {
        h = (rgb.g - rgb.b) / span;
    } else if (rgb.g == hi) {
        h = 2.0 + (rgb.b - rgb.r) / span;
    } else {
        h = 4.0 + (rgb.r - rgb.g) / span;
    }
    h *= 60.0;
    if (h < 0.0) {
        h += 360.0;
    }
    return h;
}

vec3 rgb_to_hls(vec3 rgb) {
    float hi = max(rgb.r, max(rgb.g, rgb.b));
    float lo = min(rgb.r, min(rgb.g, rgb.b));
    float light = (hi + lo) / 2.0;
    if (hi == lo) {
        return vec3(0.0, light, 0.0);
    }
    float span = hi - lo;
    float sat = light <= 0.5 ? span / (hi + lo) : span / (2.0 - hi - lo);
    return vec3(hueOf(rgb, hi, span), light, sat);
}

float hlsValue(float n1, float n2, float hue) {
    hue = hue > 360.0 ? hue - 360.0 : hue;
    if (hue < 60.0) {
        return n1 + (n2 - n1) * hue / 60.0;
    }
    if (hue < 180.0) {
        return n2;
    }
    if (hue < 240.0) {
        return n1 + (n2 - n1) * (240.0 - hue) / 60.0;
    }
    return n1;
}

vec3 hls_to_rgb(vec3 hls) {
    float hue = mod(hls.x, 360.0);
    float l = hls.y;
    float s = hls.z;
    if (s == 0.0) {
        return vec3(l);
    }
    float m2 = l <= 0.5 ? l * (1.0 + s) : l + s - l * s;
    float m1 = 2.0 * l - m2;
    return vec3(hlsValue(m1, m2, hue + 120.0), hlsValue(m1, m2, hue), hlsValue(m1, m2, hue - 120.0));
}

float decodeChannel(float c) {
    return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
}

float encodeChannel(float c) {
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

vec3 srgb_to_linear(vec3 c) {
    return vec3(decodeChannel(c.r), decodeChannel(c.g), decodeChannel(c.b));
}

vec3 linear_to_srgb(vec3 c) {
    return vec3(encodeChannel(c.r), encodeChannel(c.g), encodeChannel(c.b));
}

vec3 linear_rgb_to_xyz(vec3 rgb) {
    // columns: the XYZ of the red, green and blue primaries
    mat3 toXYZ = mat3(0.4124, 0.2126, 0.0193,
                      0.3576, 0.7152, 0.1192,
                      0.1805, 0.0722, 0.9505);
    return toXYZ * rgb;
}

vec3 xyz_to_xyY(vec3 XYZ) {
    float total = XYZ.x + XYZ.y + XYZ.z;
    if (total <= 0.0) {
        return vec3(D65_WHITE, 0.0);
    }
    return vec3(XYZ.x / total, XYZ.y / total, XYZ.y);
}
