#version 330 core
// Premultiplied colour of one slab fragment; blended "over" back to front (ONE, ONE_MINUS_SRC_ALPHA).
in vec2 vValue;
in vec3 vViewPosition;
in vec4 vColor;

uniform bool uPerVertex;
uniform samplerBuffer uTable;
uniform vec3 uTableMap;
uniform int uTableSize;
uniform float uSigmaScale;
uniform float uThickness;
uniform bool uPerspective;

out vec4 fragColor;

// TransferTable::lookup(): the continuous coordinate, then linear interpolation between two samples.
vec4 lookup(float value) {
    float m = value;
    if (uTableMap.z > 0.5) m = value > 0.0 ? log2(value) * 0.30102999566398120 : -1e30;
    float c = clamp((m - uTableMap.x) * uTableMap.y, 0.0, float(uTableSize - 1));
    int i = min(int(floor(c)), uTableSize - 1);
    vec4 a = texelFetch(uTable, i);
    vec4 b = texelFetch(uTable, min(i + 1, uTableSize - 1));
    return mix(a, b, c - float(i));
}

float slabAlpha(float opacity, float pathLength) {
    float x = opacity * uSigmaScale * pathLength;
    return x < 1e-3 ? x * (1.0 - 0.5 * x) : 1.0 - exp(-x);
}

void main() {
    if (uPerVertex) {
        fragColor = vColor;
        return;
    }
    // The value interpolated over the finite vertices only, the opacity faded by their weight.
    float w = vValue.y;
    if (w <= 0.0) discard;
    vec4 s = lookup(vValue.x / w);
    float pathLength = uThickness;
    if (uPerspective) pathLength *= length(vViewPosition) / abs(vViewPosition.z);
    float alpha = slabAlpha(s.a, pathLength) * min(w, 1.0);
    fragColor = vec4(s.rgb * alpha, alpha);
}
