/**
 * The WebGL2 renderer: particles as instanced discs, edges as instanced
 * capsules, halfplanes, particle paths. It reads a Drawing (per scene), a
 * frame's positions and the view, and never changes any of them.
 *
 * Positions go to the GPU once per frame, as an RG32F texture (instanced
 * discs and capsules fetch their centres and ends from it) and as a vertex
 * buffer. Discs and capsules that are only a few pixels wide on screen are
 * drawn as point sprites and 1-pixel lines from that buffer instead: the same
 * picture with a vertex per particle and two per edge, which a software
 * rasteriser draws several times faster. When WebGL itself runs on the CPU
 * (no GPU) and there are thousands of those, they are drawn into a pixel
 * layer by `raster.ts` instead: the same picture at a fraction of the cost.
 * When that layer can hold the whole picture (background, halfplanes and
 * paths are drawn there too; only strain colours need WebGL), it is put on a
 * 2D canvas laid over this one and WebGL draws nothing (a big scene's picture
 * is then painted in a worker while the page goes on, see `painter.ts`); otherwise it is
 * uploaded as one texture and drawn over the WebGL edges, under the WebGL
 * discs. Otherwise no per-particle or per-edge work happens on the CPU.
 * Constant strain triangles, when shown, are filled under the edges and
 * particles in the colour of their strain (three vertices each,
 * built on the CPU: a few floats per triangle).
 */

/** What fills the drawing's triangles: the frame's strain (T) and the colour map's range. */
export interface StrainFill {
  strain: Float32Array;
  range: number;
}

import type { Drawing, RGB } from "./drawing";
import { Overlays, discTriangles, edgeQuads, paintTracks2d, tracksAt } from "./overlays";
import { HALFPLANE_LINE_PX, HALFPLANE_TINT, OffThreadPainter, Painter, paintSceneOf, type PaintJob, type PaintPort, type PaintScene } from "./painter";
import { chooseRaster, isSoftwareRenderer, type PixelLayer, type PixelTransform, type RasterMode } from "./raster";
import { CAPSULE_FS, CAPSULE_VS, DISC_FS, DISC_VS, FLAT_FS, FLAT_VS, LAYER_FS, LAYER_VS, POINT_FS, POINT_VS, TRI_FS, TRI_VS } from "./shaders";
import { triangleColors } from "./strain";
import type { View } from "./view";

/** Thinnest a disc or capsule is drawn, in CSS pixels, so small things stay visible. */
const MIN_RADIUS_PX = 0.75;
/** Edges at most this radius on screen (CSS pixels) are drawn as 1-pixel lines. */
const LINE_RADIUS_PX = 0.75;
/** Discs up to this diameter on screen (device pixels) are drawn as point sprites. */
const POINT_DIAMETER_PX = 48;
/** Discs up to this diameter on screen (device pixels) may be drawn by the CPU pixel layer. */
const CPU_DISC_DIAMETER_PX = 16;
const TEX_WIDTH = 2048;
/**
 * From this many thin edges plus small discs a picture drawn wholly on the CPU is
 * painted in a worker (`offThread` "auto"): below it painting takes a few milliseconds
 * and a worker would only add its messages and a frame of delay.
 */
export const PAINT_OFF_THREAD_MIN = 50_000;

/** Whether whole CPU pictures are painted in a worker: always, never, or for big scenes. */
export type OffThreadMode = "auto" | "on" | "off";

/** How `draw` is to show its picture. */
export interface DrawOptions {
  /** The picture must be on the canvas when `draw` returns (an export, a test reading it): no worker. */
  now?: boolean;
  /** Passed to `onShown` once the picture is on the canvas. */
  step?: number;
}

/** What a picture painted in the worker is shown with once it comes back. */
interface OffThreadTag {
  drawing: Drawing;
  frame: number;
  tf: PixelTransform;
  dpr: number;
  step: number | undefined;
}

function compile(gl: WebGL2RenderingContext, vs: string, fs: string): WebGLProgram {
  const program = gl.createProgram()!;
  for (const [type, source] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]] as const) {
    const shader = gl.createShader(type)!;
    gl.shaderSource(shader, source);
    gl.compileShader(shader);
    if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {
      throw new Error(`shader failed to compile: ${gl.getShaderInfoLog(shader)}`);
    }
    gl.attachShader(program, shader);
  }
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
    throw new Error(`shader program failed to link: ${gl.getProgramInfoLog(program)}`);
  }
  return program;
}

/**
 * A triangle strip on the halfplane's solid side: `extent` along the boundary
 * each way and `depth` into the solid (by default as far as `extent`).
 */
export function halfplaneQuad(px: number, py: number, nx: number, ny: number, extent: number, depth = extent): Float32Array {
  const len = Math.hypot(nx, ny) || 1;
  const ux = nx / len;
  const uy = ny / len;
  const tx = -uy;
  const ty = ux;
  return new Float32Array([
    px - tx * extent, py - ty * extent,
    px + tx * extent, py + ty * extent,
    px - tx * extent - ux * depth, py - ty * extent - uy * depth,
    px + tx * extent - ux * depth, py + ty * extent - uy * depth,
  ]);
}

interface Uniforms {
  toClip: WebGLUniformLocation | null;
  minRadius: WebGLUniformLocation | null;
  positions: WebGLUniformLocation | null;
  texWidth: WebGLUniformLocation | null;
  color: WebGLUniformLocation | null;
  pad: WebGLUniformLocation | null;
}

function uniforms(gl: WebGL2RenderingContext, p: WebGLProgram): Uniforms {
  return {
    toClip: gl.getUniformLocation(p, "toClip"),
    minRadius: gl.getUniformLocation(p, "minRadius"),
    positions: gl.getUniformLocation(p, "positions"),
    texWidth: gl.getUniformLocation(p, "texWidth"),
    color: gl.getUniformLocation(p, "color"),
    pad: gl.getUniformLocation(p, "pad"),
  };
}

export class Renderer {
  readonly gl: WebGL2RenderingContext;
  private readonly disc: WebGLProgram;
  private readonly capsule: WebGLProgram;
  private readonly flat: WebGLProgram;
  private readonly point: WebGLProgram;
  private readonly line: WebGLProgram;
  private readonly tri: WebGLProgram;
  private readonly triToClip: WebGLUniformLocation | null;
  private readonly triVao: WebGLVertexArrayObject;
  private readonly triBuffers: { positions: WebGLBuffer; colors: WebGLBuffer };
  private triPositions = new Float32Array(0);
  private triColors = new Float32Array(0);
  private readonly u: { disc: Uniforms; capsule: Uniforms; flat: Uniforms; point: Uniforms & { pixelsPerUnit: WebGLUniformLocation | null; viewportPx: WebGLUniformLocation | null }; line: Uniforms };
  private readonly pointVao: WebGLVertexArrayObject;
  private readonly lineVao: WebGLVertexArrayObject;
  private readonly maxPointSize: number;
  private maxRadius = 0;
  private maxEdgeRadius = 0;
  private oneEdgeColor = true;
  private readonly discVao: WebGLVertexArrayObject;
  private readonly capsuleVao: WebGLVertexArrayObject;
  private readonly flatVao: WebGLVertexArrayObject;
  private readonly buffers: Record<"discCorner" | "capCorner" | "radii" | "colors" | "ends" | "edgeRadii" | "edgeColors" | "flat" | "positions" | "lineIndices", WebGLBuffer>;
  private readonly texture: WebGLTexture;
  private staging = new Float32Array(0);
  private texHeight = 0;
  private drawing: Drawing | null = null;
  /** How thin edges and small discs are drawn: "auto" picks the CPU layer on a software WebGL. */
  rasterMode: RasterMode = "auto";
  /** Other runs drawn over the scene, translucent (`overlays.ts`), at the frame index `draw` is given. */
  readonly overlays = new Overlays();
  /** The WebGL renderer's name (as the browser reports it) and whether it is a software rasteriser. */
  readonly rendererName: string;
  readonly software: boolean;
  /** Whether the last frame drew its thin edges / small discs on the CPU, and whether in the worker. */
  lastCpu = { edges: false, discs: false, whole: false, offThread: false };
  /** When a whole CPU picture is painted in a worker (`PAINT_OFF_THREAD_MIN`). */
  offThreadMode: OffThreadMode = "auto";
  /** Called with `DrawOptions.step` when a picture is on the canvas (at once, or when the worker's comes back). */
  onShown: ((step: number) => void) | null = null;
  private readonly painter = new Painter();
  /** Whether the painting worker is painting a picture now. */
  get painting(): boolean {
    return this.offThread?.painting ?? false;
  }
  private paintScene: PaintScene | null = null;
  /** The worker painting whole CPU pictures: made when first wanted; null once it failed. */
  private offThread: OffThreadPainter<OffThreadTag> | null | undefined = undefined;
  /** The drawing and size of the picture on the CPU canvas (null when none is): the worker paints only over one. */
  private cpuShown: { drawing: Drawing; width: number; height: number } | null = null;
  private readonly layerProgram: WebGLProgram;
  private readonly layerTexture: WebGLTexture;
  private layerTexSize: [number, number] = [0, 0];
  private readonly layerVao: WebGLVertexArrayObject;
  private readonly layerSampler: WebGLUniformLocation | null;

  /**
   * Draw everything on `canvas` (never on the CPU canvas): for exports, which
   * read `canvas`.
   */
  singleCanvas = false;
  private readonly cpuCtx: CanvasRenderingContext2D | null;
  private cpuImage: ImageData | null = null;

  /**
   * `canvas` takes the WebGL drawing; `cpuCanvas`, when given, lies over it
   * with the same size and is shown only while the whole picture is drawn on
   * the CPU (see the module's comment).
   */
  constructor(readonly canvas: HTMLCanvasElement, readonly cpuCanvas: HTMLCanvasElement | null = null) {
    const gl = canvas.getContext("webgl2", { antialias: false, alpha: false, preserveDrawingBuffer: false });
    if (!gl) throw new Error("this browser has no WebGL2; the player needs it");
    this.gl = gl;
    this.disc = compile(gl, DISC_VS, DISC_FS);
    this.capsule = compile(gl, CAPSULE_VS, CAPSULE_FS);
    this.flat = compile(gl, FLAT_VS, FLAT_FS);
    this.point = compile(gl, POINT_VS, POINT_FS);
    // Thin edges: the flat program on the positions buffer, drawn by edge index.
    this.line = compile(gl, FLAT_VS, FLAT_FS);
    this.tri = compile(gl, TRI_VS, TRI_FS);
    this.triToClip = gl.getUniformLocation(this.tri, "toClip");
    this.triBuffers = { positions: gl.createBuffer()!, colors: gl.createBuffer()! };
    this.u = {
      disc: uniforms(gl, this.disc), capsule: uniforms(gl, this.capsule), flat: uniforms(gl, this.flat),
      point: { ...uniforms(gl, this.point), pixelsPerUnit: gl.getUniformLocation(this.point, "pixelsPerUnit"), viewportPx: gl.getUniformLocation(this.point, "viewportPx") },
      line: uniforms(gl, this.line),
    };
    const range = gl.getParameter(gl.ALIASED_POINT_SIZE_RANGE) as Float32Array;
    this.maxPointSize = Math.min(POINT_DIAMETER_PX, range[1] ?? 1);
    const buffer = () => gl.createBuffer()!;
    this.buffers = {
      discCorner: buffer(), capCorner: buffer(), radii: buffer(), colors: buffer(),
      ends: buffer(), edgeRadii: buffer(), edgeColors: buffer(), flat: buffer(),
      positions: buffer(), lineIndices: buffer(),
    };
    gl.bindBuffer(gl.ARRAY_BUFFER, this.buffers.discCorner);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 1, -1, -1, 1, 1, 1]), gl.STATIC_DRAW);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.buffers.capCorner);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([0, -1, 1, -1, 0, 1, 1, 1]), gl.STATIC_DRAW);

    this.discVao = gl.createVertexArray()!;
    gl.bindVertexArray(this.discVao);
    this.attribute(0, this.buffers.discCorner, 2, 0);
    this.attribute(1, this.buffers.radii, 1, 1);
    this.attribute(2, this.buffers.colors, 3, 1);

    this.capsuleVao = gl.createVertexArray()!;
    gl.bindVertexArray(this.capsuleVao);
    this.attribute(0, this.buffers.capCorner, 2, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.buffers.ends);
    gl.enableVertexAttribArray(1);
    gl.vertexAttribIPointer(1, 2, gl.UNSIGNED_INT, 0, 0);
    gl.vertexAttribDivisor(1, 1);
    this.attribute(2, this.buffers.edgeRadii, 1, 1);
    this.attribute(3, this.buffers.edgeColors, 3, 1);

    this.flatVao = gl.createVertexArray()!;
    gl.bindVertexArray(this.flatVao);
    this.attribute(0, this.buffers.flat, 2, 0);

    this.pointVao = gl.createVertexArray()!;
    gl.bindVertexArray(this.pointVao);
    this.attribute(0, this.buffers.positions, 2, 0);
    this.attribute(1, this.buffers.radii, 1, 0);
    this.attribute(2, this.buffers.colors, 3, 0);

    this.triVao = gl.createVertexArray()!;
    gl.bindVertexArray(this.triVao);
    this.attribute(0, this.triBuffers.positions, 2, 0);
    this.attribute(1, this.triBuffers.colors, 3, 0);

    this.lineVao = gl.createVertexArray()!;
    gl.bindVertexArray(this.lineVao);
    this.attribute(0, this.buffers.positions, 2, 0);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, this.buffers.lineIndices);
    gl.bindVertexArray(null);

    this.texture = nearestTexture(gl);
    this.layerTexture = nearestTexture(gl);
    this.layerProgram = compile(gl, LAYER_VS, LAYER_FS);
    this.layerVao = gl.createVertexArray()!;
    this.layerSampler = gl.getUniformLocation(this.layerProgram, "layer");

    const info = gl.getExtension("WEBGL_debug_renderer_info");
    this.rendererName = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
    this.software = isSoftwareRenderer(this.rendererName);
    this.cpuCtx = cpuCanvas?.getContext("2d", { alpha: false }) ?? null;
    if (cpuCanvas) cpuCanvas.hidden = true;
  }

  private attribute(location: number, buffer: WebGLBuffer, size: number, divisor: number): void {
    const gl = this.gl;
    gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
    gl.enableVertexAttribArray(location);
    gl.vertexAttribPointer(location, size, gl.FLOAT, false, 0, 0);
    gl.vertexAttribDivisor(location, divisor);
  }

  /** Upload the per-scene arrays (radii, colours, edge ends). Call once per scene. */
  setDrawing(drawing: Drawing): void {
    const gl = this.gl;
    this.drawing = drawing;
    const upload = (buffer: WebGLBuffer, data: ArrayBufferView) => {
      gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
      gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
    };
    upload(this.buffers.radii, drawing.radii);
    upload(this.buffers.colors, drawing.colors);
    upload(this.buffers.ends, drawing.edges);
    upload(this.buffers.edgeRadii, drawing.edgeRadii);
    upload(this.buffers.edgeColors, drawing.edgeColors);
    upload(this.buffers.positions, new Float32Array(2 * drawing.n));
    gl.bindVertexArray(this.lineVao);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, drawing.edges, gl.STATIC_DRAW);
    gl.bindVertexArray(null);
    this.paintScene = paintSceneOf(drawing);
    this.painter.setScene(this.paintScene);
    this.offThread?.setScene(this.paintScene);
    this.maxRadius = drawing.radii.reduce((a, b) => Math.max(a, b), 0);
    this.maxEdgeRadius = drawing.edgeRadii.reduce((a, b) => Math.max(a, b), 0);
    // Lines are drawn in one colour: only when every edge has the same.
    const c = drawing.edgeColors;
    this.oneEdgeColor = c.every((v, k) => v === c[k % 3]);
    const width = Math.max(1, Math.min(TEX_WIDTH, drawing.n));
    this.texHeight = Math.max(1, Math.ceil(drawing.n / width));
    this.staging = new Float32Array(2 * width * this.texHeight);
    const t = drawing.triangles.length / 3;
    this.triPositions = new Float32Array(6 * t);
    this.triColors = new Float32Array(9 * t);
    gl.bindTexture(gl.TEXTURE_2D, this.texture);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RG32F, width, this.texHeight, 0, gl.RG, gl.FLOAT, this.staging);
  }

  /** Match the drawing buffer to the canvas's CSS size and the device pixel ratio. */
  resize(cssWidth: number, cssHeight: number, dpr: number): void {
    const w = Math.max(1, Math.round(cssWidth * dpr));
    const h = Math.max(1, Math.round(cssHeight * dpr));
    for (const c of [this.canvas, this.cpuCanvas]) {
      if (c && (c.width !== w || c.height !== h)) {
        c.width = w;
        c.height = h;
      }
    }
  }

  /**
   * Draw one frame: `positions` (2N float32) of the drawing's particles and,
   * per path of the drawing, the line strip's points (2K float32 each); with
   * `fill`, the drawing's triangles filled by their strain; `frame`, the frame
   * store's index of `positions`, is where the overlay tracks are read (negative: none drawn).
   * A big scene's whole CPU picture may reach the canvas a moment later, from the painting
   * worker, unless `options.now`; `onShown` says when it is there.
   */
  draw(positions: Float32Array, view: View, paths: Float32Array[], fill: StrainFill | null = null, frame = -1, options: DrawOptions = {}): void {
    const d = this.drawing;
    const plan = d ? this.plan(d, view) : null;
    const shown = fill !== null && d !== null && d.triangles.length > 0;
    const whole = plan !== null && d !== null && plan.cpuDiscs && (plan.edgeCount === 0 || plan.cpuEdges) &&
      !shown && this.cpuCtx !== null && !this.singleCanvas;
    this.lastCpu = { edges: plan?.cpuEdges ?? false, discs: plan?.cpuDiscs ?? false, whole, offThread: false };
    if (this.cpuCanvas && this.cpuCanvas.hidden === whole) this.cpuCanvas.hidden = !whole;
    if (whole) {
      const job = this.paintJob(d, positions, view, paths, plan.cpuEdges, true, true);
      const primitives = (plan.cpuEdges ? plan.edgeCount : 0) + d.n;
      const tag: OffThreadTag = { drawing: d, frame, tf: job.tf, dpr: job.dpr, step: options.step };
      const worker = options.now ? null : this.offThreadFor(d, primitives);
      if (worker) {
        this.lastCpu.offThread = true;
        worker.request(job, tag);
        return;
      }
      this.offThread?.cancel();
      const layer = this.painter.paint(job);
      if (!this.cpuImage || this.cpuImage.data.buffer !== layer.bytes.buffer) {
        // The layer's pixels are opaque here, so premultiplied and straight RGBA are the same bytes.
        this.cpuImage = new ImageData(new Uint8ClampedArray(layer.bytes.buffer), layer.width, layer.height);
      }
      this.showCpuPicture(this.cpuImage, tag);
      return;
    }
    this.cpuShown = null;
    this.drawWebgl(d, plan, positions, view, paths, shown ? fill : null, frame);
    if (options.step !== undefined) this.onShown?.(options.step);
  }

  /** The picture drawn by WebGL (with the pixel layer as a texture where `plan` says); `fill` when triangles are filled. */
  private drawWebgl(d: Drawing | null, plan: DrawPlan | null, positions: Float32Array, view: View, paths: Float32Array[], fill: StrainFill | null, frame: number): void {
    const gl = this.gl;
    const bg = d ? d.background : [1, 1, 1];
    gl.viewport(0, 0, this.canvas.width, this.canvas.height);
    gl.clearColor(bg[0]!, bg[1]!, bg[2]!, 1);
    gl.clear(gl.COLOR_BUFFER_BIT);
    if (!d || !plan) return;
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    const toClip = view.clipMatrix();
    const minRadius = MIN_RADIUS_PX / view.scale;

    this.drawHalfplanes(d, view, toClip);
    if (fill) this.drawTriangles(d, positions, fill, toClip);
    paths.forEach((points, k) => {
      const color = d.paths[k]?.color ?? [0, 0, 0];
      this.drawFlat(points, gl.LINE_STRIP, toClip, [...color, 1] as [number, number, number, number]);
    });

    if (d.n === 0) return;
    const n = d.n;
    const xy = positions.subarray(0, Math.min(positions.length, 2 * n));
    const scale = view.scale;
    const dpr = this.dpr(view);
    const { thinEdges, asPoints, edgeCount, cpuEdges, cpuDiscs } = plan;
    // Lines are drawn by GL in one colour only (per-edge colours need capsules or the CPU layer).
    const asLines = !cpuEdges && thinEdges && this.oneEdgeColor;
    const glPoints = !cpuDiscs && asPoints;
    if (asLines || glPoints) {
      gl.bindBuffer(gl.ARRAY_BUFFER, this.buffers.positions);
      gl.bufferSubData(gl.ARRAY_BUFFER, 0, xy);
    }
    const width = Math.max(1, Math.min(TEX_WIDTH, n));
    const glCapsules = edgeCount > 0 && !cpuEdges && !asLines;
    const glDiscs = !cpuDiscs && !asPoints;
    if (glCapsules || glDiscs) {
      this.staging.set(xy);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_2D, this.texture);
      gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, width, this.texHeight, gl.RG, gl.FLOAT, this.staging);
    }

    // Edges under particles: GL edges, then the CPU layer (edges and/or discs), then GL discs.
    if (edgeCount > 0 && asLines) {
      // Thin edges: lines in the first edge's colour.
      const c = d.edgeColors;
      gl.useProgram(this.line);
      gl.uniformMatrix3fv(this.u.line.toClip, false, toClip);
      gl.uniform4f(this.u.line.color, c[0]!, c[1]!, c[2]!, 1);
      gl.bindVertexArray(this.lineVao);
      gl.disable(gl.BLEND); // opaque lines: blending would only cost time
      gl.drawElements(gl.LINES, 2 * edgeCount, gl.UNSIGNED_INT, 0);
      gl.enable(gl.BLEND);
    } else if (glCapsules) {
      gl.useProgram(this.capsule);
      this.setCommon(this.u.capsule, toClip, minRadius, width);
      gl.bindVertexArray(this.capsuleVao);
      gl.drawArraysInstanced(gl.TRIANGLE_STRIP, 0, 4, edgeCount);
    }
    if (cpuEdges || cpuDiscs) this.drawLayer(this.painter.paint(this.paintJob(d, xy, view, [], cpuEdges, cpuDiscs, false)));
    if (glPoints) {
      gl.useProgram(this.point);
      gl.uniformMatrix3fv(this.u.point.toClip, false, toClip);
      gl.uniform1f(this.u.point.minRadius, minRadius);
      gl.uniform1f(this.u.point.pixelsPerUnit, scale * dpr);
      gl.uniform2f(this.u.point.viewportPx, this.canvas.width, this.canvas.height);
      gl.bindVertexArray(this.pointVao);
      gl.drawArrays(gl.POINTS, 0, n);
    } else if (glDiscs) {
      gl.useProgram(this.disc);
      this.setCommon(this.u.disc, toClip, minRadius, width);
      gl.bindVertexArray(this.discVao);
      gl.drawArraysInstanced(gl.TRIANGLE_STRIP, 0, 4, n);
    }
    gl.bindVertexArray(null);
    this.drawOverlays(d, frame, toClip, minRadius);
  }

  /** The overlay tracks over the WebGL drawing: each track's edges, then its discs, in its colour and opacity. */
  private drawOverlays(d: Drawing, frame: number, toClip: Float32Array, minRadius: number): void {
    for (const f of tracksAt(this.overlays, frame, d)) {
      const colour: [number, number, number, number] = [...f.track.colour, f.track.alpha];
      if (f.edges.length > 0) this.drawFlat(edgeQuads(f.xy, f.edges, f.edgeRadii ?? 0, minRadius), this.gl.TRIANGLES, toClip, colour);
      this.drawFlat(discTriangles(f.xy, f.radii, minRadius), this.gl.TRIANGLES, toClip, colour);
    }
  }

  /** The overlay tracks on the CPU canvas, over the picture drawn there (for its frame and transform). */
  private paintOverlays(d: Drawing, frame: number, tf: PixelTransform, dpr: number): void {
    const frames = tracksAt(this.overlays, frame, d);
    if (frames.length === 0 || !this.cpuCtx) return;
    paintTracks2d(this.cpuCtx, frames, tf, MIN_RADIUS_PX * dpr);
  }

  /** Device pixels per CSS pixel of the canvas in `view`. */
  private dpr(view: View): number {
    return this.canvas.width / Math.max(1, view.width);
  }

  /** How this frame's edges and discs are drawn: by WebGL (as what) or on the CPU. */
  private plan(d: Drawing, view: View): DrawPlan {
    const scale = view.scale;
    const thinEdges = this.maxEdgeRadius * scale <= LINE_RADIUS_PX;
    const discPx = 2 * Math.max(this.maxRadius, MIN_RADIUS_PX / scale) * scale * this.dpr(view);
    const edgeCount = d.edges.length / 2;
    const cpu = chooseRaster(this.rasterMode, this.software,
      (thinEdges ? edgeCount : 0) + (discPx <= CPU_DISC_DIAMETER_PX ? d.n : 0));
    return {
      thinEdges, edgeCount,
      asPoints: discPx + 4 <= this.maxPointSize, // the sprite is ceil(2r + 3) pixels
      cpuEdges: cpu && thinEdges && edgeCount > 0,
      // Forced onto the CPU, discs of every size are drawn there (the same picture as WebGL's).
      cpuDiscs: cpu && d.n > 0 && (this.rasterMode === "cpu" || discPx <= CPU_DISC_DIAMETER_PX),
    };
  }

  /** What the painter paints for this frame at the canvas's size (see `PaintJob`). */
  private paintJob(d: Drawing, positions: Float32Array, view: View, paths: Float32Array[], edges: boolean, discs: boolean, opaque: boolean): PaintJob {
    const w = this.canvas.width;
    const h = this.canvas.height;
    const dpr = this.dpr(view);
    const s = view.scale * dpr;
    return {
      width: w, height: h, dpr, minRadiusPx: MIN_RADIUS_PX * dpr,
      tf: { ox: w / 2 - view.cx * s, oy: h / 2 + view.cy * s, s },
      xy: positions.subarray(0, Math.min(positions.length, 2 * d.n)), paths, edges, discs, opaque,
    };
  }

  /** The worker to paint this whole CPU picture in, or null to paint it here (see `PAINT_OFF_THREAD_MIN`). */
  private offThreadFor(d: Drawing, primitives: number): OffThreadPainter<OffThreadTag> | null {
    const wanted = this.offThreadMode === "on" || (this.offThreadMode === "auto" && primitives >= PAINT_OFF_THREAD_MIN);
    // Only over a picture of this drawing at this size: the first one (a new scene, a new
    // size, the CPU canvas shown again) is painted here, so the canvas never shows another.
    const shown = this.cpuShown;
    if (!wanted || shown?.drawing !== d || shown.width !== this.canvas.width || shown.height !== this.canvas.height) return null;
    if (this.offThread === undefined) this.offThread = this.startOffThread();
    return this.offThread;
  }

  private startOffThread(): OffThreadPainter<OffThreadTag> | null {
    try {
      const worker = new Worker(new URL("./paintWorker.ts", import.meta.url), { type: "module" });
      worker.onerror = (event) => {
        console.warn("the painting worker failed; pictures are painted on the page's thread", event.message);
        this.offThread = null;
      };
      const painter = new OffThreadPainter<OffThreadTag>(worker as unknown as PaintPort, (pixels, w, h, tag) => {
        // A picture for a scene, size or way of drawing that is no longer the current one is dropped.
        if (tag.drawing !== this.drawing || !this.lastCpu.whole || w !== this.canvas.width || h !== this.canvas.height) return;
        this.showCpuPicture(new ImageData(new Uint8ClampedArray(pixels), w, h), tag);
      });
      if (this.paintScene) painter.setScene(this.paintScene);
      return painter;
    } catch (err) {
      console.warn("no painting worker; pictures are painted on the page's thread", err);
      return null;
    }
  }

  /** A whole CPU picture onto the CPU canvas, its overlay tracks over it. */
  private showCpuPicture(image: ImageData, tag: OffThreadTag): void {
    this.cpuCtx!.putImageData(image, 0, 0);
    this.paintOverlays(tag.drawing, tag.frame, tag.tf, tag.dpr);
    this.cpuShown = { drawing: tag.drawing, width: image.width, height: image.height };
    if (tag.step !== undefined) this.onShown?.(tag.step);
  }

  /** The pixel layer uploaded as one texture and laid (premultiplied) over the WebGL drawing. */
  private drawLayer(layer: PixelLayer): void {
    const gl = this.gl;
    const w = layer.width;
    const h = layer.height;
    gl.activeTexture(gl.TEXTURE1);
    gl.bindTexture(gl.TEXTURE_2D, this.layerTexture);
    if (this.layerTexSize[0] !== w || this.layerTexSize[1] !== h) {
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, w, h, 0, gl.RGBA, gl.UNSIGNED_BYTE, layer.bytes);
      this.layerTexSize = [w, h];
    } else {
      gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, layer.bytes);
    }
    gl.useProgram(this.layerProgram);
    gl.uniform1i(this.layerSampler, 1);
    gl.bindVertexArray(this.layerVao);
    gl.blendFunc(gl.ONE, gl.ONE_MINUS_SRC_ALPHA); // the layer is premultiplied
    gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    gl.activeTexture(gl.TEXTURE0);
  }

  private drawTriangles(d: Drawing, xy: Float32Array, fill: StrainFill, toClip: Float32Array): void {
    const gl = this.gl;
    const tris = d.triangles;
    const out = this.triPositions;
    for (let k = 0; k < tris.length; k++) {
      const i = tris[k]!;
      out[2 * k] = xy[2 * i]!;
      out[2 * k + 1] = xy[2 * i + 1]!;
    }
    triangleColors(fill.strain.subarray(0, tris.length / 3), fill.range, this.triColors);
    gl.useProgram(this.tri);
    gl.uniformMatrix3fv(this.triToClip, false, toClip);
    gl.bindVertexArray(this.triVao);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.triBuffers.positions);
    gl.bufferData(gl.ARRAY_BUFFER, out, gl.STREAM_DRAW);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.triBuffers.colors);
    gl.bufferData(gl.ARRAY_BUFFER, this.triColors, gl.STREAM_DRAW);
    gl.disable(gl.BLEND); // opaque fill
    gl.drawArrays(gl.TRIANGLES, 0, tris.length);
    gl.enable(gl.BLEND);
    gl.bindVertexArray(null);
  }

  private setCommon(u: Uniforms, toClip: Float32Array, minRadius: number, width: number): void {
    const gl = this.gl;
    gl.uniformMatrix3fv(u.toClip, false, toClip);
    gl.uniform1f(u.minRadius, minRadius);
    // A pixel and a half, in scene units: room for the anti-aliased rim (minRadius is 0.75 px).
    gl.uniform1f(u.pad, 2 * minRadius);
    gl.uniform1i(u.positions, 0);
    gl.uniform1i(u.texWidth, width);
  }

  private drawHalfplanes(d: Drawing, view: View, toClip: Float32Array): void {
    // Far enough to cover any view, near enough for float32 precision.
    const extent = view.half * 1000 + Math.hypot(view.cx, view.cy);
    for (const h of d.halfplanes) {
      const c: RGB = h.color;
      this.drawFlat(halfplaneQuad(h.px, h.py, h.nx, h.ny, extent), this.gl.TRIANGLE_STRIP, toClip, [c[0], c[1], c[2], HALFPLANE_TINT]);
      // The boundary line in the halfplane's colour.
      const w = HALFPLANE_LINE_PX / view.scale;
      this.drawFlat(boundaryStrip(h.px, h.py, h.nx, h.ny, extent, w), this.gl.TRIANGLE_STRIP, toClip, [c[0], c[1], c[2], 1]);
    }
  }

  private drawFlat(points: Float32Array, mode: number, toClip: Float32Array, color: [number, number, number, number]): void {
    if (points.length < 4) return;
    const gl = this.gl;
    gl.useProgram(this.flat);
    gl.uniformMatrix3fv(this.u.flat.toClip, false, toClip);
    gl.uniform4fv(this.u.flat.color, color);
    gl.bindVertexArray(this.flatVao);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.buffers.flat);
    gl.bufferData(gl.ARRAY_BUFFER, points, gl.STREAM_DRAW);
    gl.drawArrays(mode, 0, points.length / 2);
    gl.bindVertexArray(null);
  }
}

/** How one frame's edges and discs are drawn. */
interface DrawPlan {
  /** Edges are at most a line's width on screen. */
  thinEdges: boolean;
  edgeCount: number;
  /** WebGL would draw the discs as point sprites. */
  asPoints: boolean;
  /** Thin edges / small discs are drawn on the CPU. */
  cpuEdges: boolean;
  cpuDiscs: boolean;
}

/** A texture sampled at texel centres (no filtering, no wrapping). */
function nearestTexture(gl: WebGL2RenderingContext): WebGLTexture {
  const texture = gl.createTexture()!;
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  return texture;
}

/** A thin strip of width `w` along the halfplane's boundary line, on its solid side. */
export function boundaryStrip(px: number, py: number, nx: number, ny: number, extent: number, w: number): Float32Array {
  return halfplaneQuad(px, py, nx, ny, extent, w);
}
