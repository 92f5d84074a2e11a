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

/**
 * Discs: one instanced quad per particle, cut to a circle in the fragment
 * shader. The quad reaches `pad` (scene units: a pixel) beyond the disc, so
 * that the anti-aliased rim (coverage r + 1/2 - d pixels) is never cut flat
 * where the circle touches the quad's sides.
 */
export const DISC_VS = `#version 300 es
layout(location = 0) in vec2 corner;
layout(location = 1) in float radius;
layout(location = 2) in vec3 color;
uniform mat3 toClip;
uniform float minRadius;
uniform float pad;
${FETCH}
out vec2 local;
out vec3 vColor;
void main() {
  vec2 c = positionOf(gl_InstanceID);
  float r = max(radius, minRadius);
  float reach = r + pad;
  local = corner * (reach / r);
  vColor = color;
  vec3 p = toClip * vec3(c + corner * reach, 1.0);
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
uniform float pad;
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
  // As the discs': the quad reaches a pixel beyond the capsule, for its anti-aliased rim.
  float reach = r + pad;
  world = a + dir * mix(-reach, len + reach, corner.x) + perp * (corner.y * reach);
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
 * instanced quad (far fewer triangles for a software rasteriser). The
 * coverage is computed from the fragment's window position and the disc's
 * centre, not from gl_PointCoord: a rasteriser may round a sprite's size, and
 * the disc must keep its radius (and its rim) whatever the square drawn.
 */
export const POINT_VS = `#version 300 es
layout(location = 0) in vec2 position;
layout(location = 1) in float radius;
layout(location = 2) in vec3 color;
uniform mat3 toClip;
uniform float pixelsPerUnit;   // device pixels per scene unit
uniform float minRadius;
uniform vec2 viewportPx;       // the drawing buffer's size in device pixels
out vec3 vColor;
flat out vec2 centrePx;
flat out float radiusPx;
void main() {
  vColor = color;
  radiusPx = max(radius, minRadius) * pixelsPerUnit;
  // Room for the anti-aliased rim (r + 1/2) and a rounded-down size.
  gl_PointSize = ceil(2.0 * radiusPx + 3.0);
  ${TO_CLIP}
  centrePx = (gl_Position.xy * 0.5 + 0.5) * viewportPx;
}`;

export const POINT_FS = `#version 300 es
precision highp float;
in vec3 vColor;
flat in vec2 centrePx;
flat in float radiusPx;
out vec4 outColor;
void main() {
  float d = distance(gl_FragCoord.xy, centrePx);  // pixels from the centre
  float alpha = clamp(radiusPx + 0.5 - d, 0.0, 1.0);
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
