#version 330 core
// Wireframes (bounding box, clip box) in view space.
layout(location = 0) in vec3 aViewPosition;
uniform mat4 uProjection;
void main() {
    gl_Position = uProjection * vec4(aViewPosition, 1.0);
}
