#version 330 core
// The data's boundary surface, peeled layer by layer for the occupancy (GlCompositor::setBoundary).
// Positions are relative to the surface's origin.
layout(location = 0) in vec3 aPosition;

uniform mat4 uProjection; // view space -> clip space (with the tile's window applied)
uniform mat4 uToView;     // surface coordinates -> view space relative to uOrigin
uniform vec3 uOrigin;     // the frame's view-space origin

out float vViewZ;

void main() {
    vec3 view = uOrigin + (uToView * vec4(aPosition, 1.0)).xyz;
    vViewZ = view.z;
    gl_Position = uProjection * vec4(view, 1.0);
}
