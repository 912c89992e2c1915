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
// Occupancy (GlCompositor::setBoundary): the slab counts only the part of its depth range inside the data.
uniform bool uOccupancy;
uniform sampler2DArray uLayers; // per pixel, the view-space depths of the boundary's layers, nearest first,
                                // four per texel (layer k: channel k % 4 of array layer k / 4)
uniform int uLayerCount;        // layers peeled (a pixel's come first; the one after its last holds kNoLayer)
uniform bool uLayerOverflow;    // a pixel whose layer uLayerCount is used has more: it keeps the whole slab
uniform bool uConvexLayers;     // texel 0 holds (nearest z, -farthest z), -1e30 where the ray misses
uniform float uZNear;           // the slab's depth range, view space
uniform float uZFar;
uniform bool uClipped;          // intersect with the clip box as well
uniform mat4 uViewToBox;        // view space -> the clip box's unit cube

out vec4 fragColor;

const float kNoLayer = 1e30;

vec4 texelOfLayers(int g) { return texelFetch(uLayers, ivec3(ivec2(gl_FragCoord.xy), g), 0); }
float pick(vec4 v, int i) { return i == 0 ? v.x : i == 1 ? v.y : i == 2 ? v.z : v.w; }
// How many of the texel's layers are a pixel's (its layers come first; the one after its last holds kNoLayer).
int usedIn(vec4 t) {
    bvec4 used = lessThan(t, vec4(kNoLayer));
    return !used.x ? 0 : !used.y ? 1 : !used.z ? 2 : !used.w ? 3 : 4;
}

// The fraction of the slab's thickness that lies inside the data (and the clip box) along this pixel's ray, as
// CpuCompositor computes it: the crossings pair up as entry, exit; an odd count leaves the nearest exit without
// an entry (the ray starts inside).
float insideFraction() {
    float zNear = uZNear, zFar = uZFar;
    if (uClipped) {
        vec3 o = uPerspective ? vec3(0.0) : vec3(vViewPosition.xy, 0.0);
        vec3 d = uPerspective ? vViewPosition : vec3(0.0, 0.0, -1.0);
        vec3 ob = (uViewToBox * vec4(o, 1.0)).xyz, db = (uViewToBox * vec4(d, 0.0)).xyz;
        vec3 ta = (vec3(0.0) - ob) / db, tb = (vec3(1.0) - ob) / db;
        vec3 lo = min(ta, tb), hi = max(ta, tb);
        float t0 = max(lo.x, max(lo.y, lo.z)), t1 = min(hi.x, min(hi.y, hi.z));
        if (!(t0 <= t1)) return 0.0;
        float za = o.z + t0 * d.z, zb = o.z + t1 * d.z;
        zNear = min(zNear, max(za, zb));
        zFar = max(zFar, min(za, zb));
    }
    if (!(zNear > zFar)) return 0.0;
    vec4 first = texelOfLayers(0);
    if (uConvexLayers) {
        if (first.x < -1e29) return 0.0;
        float entryZ = first.x, exitZ = -first.y;
        return min(1.0, max(0.0, min(zNear, entryZ) - max(zFar, exitZ)) / uThickness);
    }
    int n = usedIn(first);
    // Layers in later texels only when a pixel has more than four.
    if (n < 4 || (uLayerCount <= 4 && !uLayerOverflow)) {
        if (uLayerOverflow && n > uLayerCount) return min(1.0, (zNear - zFar) / uThickness);
        // The common case, in registers: at most two intervals (entry, exit), the first one starting at the eye
        // when n is odd (n <= 4 here).
        bool odd = n % 2 == 1;
        vec2 entries = odd ? vec2(kNoLayer, first.y) : first.xz;
        vec2 exits = odd ? first.xz : first.yw;
        vec2 valid = vec2(n >= 1 ? 1.0 : 0.0, n >= 3 ? 1.0 : 0.0);
        vec2 lengths = max(vec2(0.0), min(vec2(zNear), entries) - max(vec2(zFar), exits));
        return min(1.0, dot(valid, lengths) / uThickness);
    }
    for (int g = 1; g <= uLayerCount / 4; ++g) {
        int m = usedIn(texelOfLayers(g));
        n += m;
        if (m < 4) break;
    }
    if (uLayerOverflow && n > uLayerCount) return min(1.0, (zNear - zFar) / uThickness);
    n = min(n, uLayerCount);
    // From the nearest crossing: intervals (entry, exit), the first one starting at the eye when n is odd. Stop
    // at the first interval that lies behind the slab (the later ones lie further behind).
    float inside = 0.0;
    int k = 0, group = 0;
    vec4 t = first;
    bool startsInside = n % 2 == 1;
    while (k < n) {
        float entryZ = kNoLayer;
        if (startsInside) {
            startsInside = false;
        } else {
            if (k / 4 != group) t = texelOfLayers(group = k / 4);
            entryZ = pick(t, k % 4);
            ++k;
        }
        if (entryZ <= zFar) break;
        if (k / 4 != group) t = texelOfLayers(group = k / 4);
        float exitZ = pick(t, k % 4);
        ++k;
        float a = max(zFar, exitZ), b = min(zNear, entryZ);
        if (b > a) inside += b - a;
    }
    return min(1.0, inside / uThickness);
}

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
    float fraction = 1.0;
    if (uOccupancy) {
        fraction = insideFraction();
        if (fraction <= 0.0) discard;
    }
    if (uPerVertex) {
        fragColor = vColor;
        // The same extinction over the shorter path: alpha' = 1 - (1 - alpha)^fraction.
        if (fraction < 1.0 && vColor.a > 0.0) {
            float a = 1.0 - pow(1.0 - min(vColor.a, 0.999999), fraction);
            fragColor = vColor * (a / vColor.a);
        }
        return;
    }
    // The value interpolated over the finite vertices only, the opacity faded by their weight.
    float w = vValue.y;
    if (w <= 0.0) discard;
    vec4 s = lookup(vValue.x / w);
    float pathLength = uThickness * fraction;
    if (uPerspective) pathLength *= length(vViewPosition) / abs(vViewPosition.z);
    float alpha = slabAlpha(s.a, pathLength) * min(w, 1.0);
    fragColor = vec4(s.rgb * alpha, alpha);
}
