#version 330 core
// One slab's triangles on its mid-plane. Positions are relative to the frame origin (view space); values
// come as (w * value, w) with w = 0 at a NaN (transparent) vertex and 1 elsewhere.
layout(location = 0) in vec2 aPosition;
layout(location = 1) in vec2 aValue;

uniform mat4 uProjection;  // view space -> clip space (with the tile's window applied)
uniform vec3 uOrigin;      // view-space point the slab coordinates are relative to
uniform float uPlaneZ;     // the slab's plane, relative to uOrigin.z
uniform bool uPerVertex;   // classify here (Gouraud) instead of per fragment
uniform samplerBuffer uTable; // TransferTable samples: rgb + opacity per unit distance
uniform vec3 uTableMap;    // offset, factor, log scale (1) or linear (0)
uniform int uTableSize;
uniform float uSigmaScale; // 1 / unit distance
uniform float uThickness;
uniform bool uPerspective;

out vec2 vValue;
out vec3 vViewPosition;
out vec4 vColor;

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
    // 1 - exp(-x) loses its digits in float for small x; the series does not.
    return x < 1e-3 ? x * (1.0 - 0.5 * x) : 1.0 - exp(-x);
}

void main() {
    vViewPosition = uOrigin + vec3(aPosition, uPlaneZ);
    gl_Position = uProjection * vec4(vViewPosition, 1.0);
    vValue = aValue;
    vColor = vec4(0.0);
    if (uPerVertex && aValue.y > 0.0) {
        vec4 s = lookup(aValue.x / aValue.y);
        float pathLength = uThickness;
        if (uPerspective) pathLength *= length(vViewPosition) / abs(vViewPosition.z);
        float alpha = slabAlpha(s.a, pathLength);
        vColor = vec4(s.rgb * alpha, alpha);
    }
}
