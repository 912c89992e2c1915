#version 330 core
// One depth-peeling pass over the boundary surface: of the fragments behind the layer peeled before (ordered by
// window depth, then by primitive, so that coincident faces are each a layer of their own), the depth test keeps
// the nearest. Attachment 0 is this pass's layer of view-space depths, attachment 1 its (depth, primitive) key.
in float vViewZ;

uniform usampler2D uPrevious; // the key of the layer peeled before
uniform bool uFirst;          // the first pass: nothing peeled yet
uniform bool uConvex;         // one pass, MAX blending: (view z, -view z), the nearest and the farthest crossing

layout(location = 0) out vec4 outViewZ; // the write mask keeps the layer's channel
layout(location = 1) out uvec2 outKey;

void main() {
    // Window depths lie in [0, 1], where the order of the bit patterns is the order of the floats.
    if (uConvex) {
        outViewZ = vec4(vViewZ, -vViewZ, 0.0, 0.0);
        outKey = uvec2(0u);
        return;
    }
    uvec2 key = uvec2(floatBitsToUint(gl_FragCoord.z), uint(gl_PrimitiveID));
    if (!uFirst) {
        uvec2 previous = texelFetch(uPrevious, ivec2(gl_FragCoord.xy), 0).xy;
        if (key.x < previous.x || (key.x == previous.x && key.y <= previous.y)) discard;
    }
    outViewZ = vec4(vViewZ);
    outKey = key;
}
