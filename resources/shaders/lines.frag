#version 330 core
uniform vec4 uColor; // premultiplied, opaque
out vec4 fragColor;
void main() {
    fragColor = uColor;
}
