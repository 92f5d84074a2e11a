/** GLSL ES 3.0 sources of the renderer's three programs. */

/** Particle positions are read from an RG32F texture, one texel per particle. */
const FETCH = `
uniform highp sampler2D positions;
uniform int texWidth;
vec2 positionOf(int i) {
  return texelFetch(positions, ivec2(i % texWidth, i / texWidth), 0).xy;
}`;

/** The vertex shaders' last line for a `position` in scene units. */
const TO_CLIP = "gl_Position = vec4((toClip * vec3(position, 1.0)).xy, 0.0, 1.0);";

/** Discs: one instanced quad per particle, cut to a circle in the fragment shader. */
export const DISC_VS = `#version 300 es
layout(location = 0) in vec2 corner;
layout(location = 1) in float radius;
layout(location = 2) in vec3 color;
uniform mat3 toClip;
uniform float minRadius;
${FETCH}
out vec2 local;
out vec3 vColor;
void main() {
  vec2 c = positionOf(gl_InstanceID);
  float r = max(radius, minRadius);
  local = corner;
  vColor = color;
  vec3 p = toClip * vec3(c + corner * r, 1.0);
  gl_Position = vec4(p.xy, 0.0, 1.0);
}`;

export const DISC_FS = `#version 300 es
precision highp float;
in vec2 local;
in vec3 vColor;
out vec4 outColor;
void main() {
  float d = length(local);
  float aa = max(fwidth(d), 1e-4);
  float alpha = clamp((1.0 - d) / aa + 0.5, 0.0, 1.0);
  if (alpha <= 0.0) discard;
  outColor = vec4(vColor, alpha);
}`;

/** Capsules: one instanced quad per edge around the segment, cut by distance to it. */
export const CAPSULE_VS = `#version 300 es
layout(location = 0) in vec2 corner;       // x in {0, 1} along, y in {-1, 1} across
layout(location = 1) in uvec2 ends;
layout(location = 2) in float radius;
layout(location = 3) in vec3 color;
uniform mat3 toClip;
uniform float minRadius;
${FETCH}
out vec2 world;
flat out vec2 a;
flat out vec2 b;
flat out float r;
out vec3 vColor;
void main() {
  a = positionOf(int(ends.x));
  b = positionOf(int(ends.y));
  r = max(radius, minRadius);
  vec2 d = b - a;
  float len = length(d);
  vec2 dir = len > 0.0 ? d / len : vec2(1.0, 0.0);
  vec2 perp = vec2(-dir.y, dir.x);
  world = a + dir * mix(-r, len + r, corner.x) + perp * (corner.y * r);
  vColor = color;
  vec3 p = toClip * vec3(world, 1.0);
  gl_Position = vec4(p.xy, 0.0, 1.0);
}`;

export const CAPSULE_FS = `#version 300 es
precision highp float;
in vec2 world;
flat in vec2 a;
flat in vec2 b;
flat in float r;
in vec3 vColor;
out vec4 outColor;
void main() {
  vec2 ab = b - a;
  float h = clamp(dot(world - a, ab) / max(dot(ab, ab), 1e-30), 0.0, 1.0);
  float d = length(world - a - ab * h);
  float aa = max(fwidth(d), 1e-9);
  float alpha = clamp((r - d) / aa + 0.5, 0.0, 1.0);
  if (alpha <= 0.0) discard;
  outColor = vec4(vColor, alpha);
}`;

/** Filled triangles with a colour per vertex (constant strain triangles by their strain). */
export const TRI_VS = `#version 300 es
layout(location = 0) in vec2 position;
layout(location = 1) in vec3 color;
uniform mat3 toClip;
out vec3 vColor;
void main() {
  vColor = color;
  ${TO_CLIP}
}`;

export const TRI_FS = `#version 300 es
precision highp float;
in vec3 vColor;
out vec4 outColor;
void main() { outColor = vec4(vColor, 1.0); }`;

/** Plain geometry (halfplanes, paths) in one colour. */
export const FLAT_VS = `#version 300 es
layout(location = 0) in vec2 position;
uniform mat3 toClip;
void main() {
  ${TO_CLIP}
}`;

export const FLAT_FS = `#version 300 es
precision highp float;
uniform vec4 color;
out vec4 outColor;
void main() { outColor = color; }`;

/**
 * Small discs as point sprites: one vertex per particle instead of an
 * instanced quad (far fewer triangles for a software rasteriser).
 */
export const POINT_VS = `#version 300 es
layout(location = 0) in vec2 position;
layout(location = 1) in float radius;
layout(location = 2) in vec3 color;
uniform mat3 toClip;
uniform float pixelsPerUnit;   // device pixels per scene unit
uniform float minRadius;
out vec3 vColor;
out float sizePx;
void main() {
  vColor = color;
  sizePx = 2.0 * max(radius, minRadius) * pixelsPerUnit + 1.0;
  gl_PointSize = sizePx;
  ${TO_CLIP}
}`;

export const POINT_FS = `#version 300 es
precision highp float;
in vec3 vColor;
in float sizePx;
out vec4 outColor;
void main() {
  float d = length(gl_PointCoord * 2.0 - 1.0) * sizePx * 0.5;  // pixels from the centre
  float alpha = clamp(sizePx * 0.5 - 0.5 - d + 0.5, 0.0, 1.0);
  if (alpha <= 0.0) discard;
  outColor = vec4(vColor, alpha);
}`;


/**
 * The CPU-drawn pixel layer (premultiplied RGBA, row 0 at the top) over the
 * whole canvas: one triangle strip, no vertex buffer.
 */
export const LAYER_VS = `#version 300 es
out vec2 uv;
void main() {
  vec2 c = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1));
  uv = vec2(c.x, 1.0 - c.y);   // the layer's first row is the canvas's top
  gl_Position = vec4(c * 2.0 - 1.0, 0.0, 1.0);
}`;

export const LAYER_FS = `#version 300 es
precision mediump float;
uniform sampler2D layer;
in vec2 uv;
out vec4 outColor;
void main() { outColor = texture(layer, uv); }`;
