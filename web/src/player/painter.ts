/**
 * The whole picture of a frame painted into a CPU pixel layer (`raster.ts`):
 * background and halfplanes, paths, thin edges, small discs. The renderer
 * paints on the page's main thread with it, or hands the work to a worker
 * (`paintWorker.ts`) through `OffThreadPainter` and puts the pixels that come
 * back on its 2D canvas.
 *
 * Why a worker: a 100,000-particle cloth takes 10-15 ms a frame to paint,
 * most of what the main thread can spend on a frame besides receiving it,
 * plotting it and the browser's own work. In a worker the painting of frame
 * k runs beside the main thread's receiving of frame k + 1, on the second
 * core. What crosses: the scene's arrays once (`PaintScene`), then per
 * picture its positions (copied: 0.8 MB) and its pixels (moved, not copied,
 * both ways).
 */

import type { Drawing } from "./drawing";
import { packColors, PixelLayer, stripEdges, type PixelTransform } from "./raster";

/** A halfplane's solid side is tinted with its colour at this opacity... */
export const HALFPLANE_TINT = 0.18;
/** ...and its boundary is a line this wide (CSS pixels) on that side. */
export const HALFPLANE_LINE_PX = 1.5;

/** What painting needs of a scene: plain arrays and numbers (it is sent to a worker as it is). */
export interface PaintScene {
  /** Particle indices of the edges (2E). */
  edges: Uint32Array;
  /** Particle radii (N, scene units). */
  radii: Float32Array;
  /** Packed opaque colours (`packColors`) of the particles (N), edges (E) and paths (one each). */
  colors: Uint32Array;
  edgeColors: Uint32Array;
  pathColors: Uint32Array;
  /** Packed background colour. */
  background: number;
  /** Halfplanes: a point (px, py) on the boundary, the normal (nx, ny), the packed colour. */
  halfplanes: { px: number; py: number; nx: number; ny: number; color: number }[];
}

/** The scene's arrays as painting takes them (packed once per scene). */
export function paintSceneOf(d: Drawing): PaintScene {
  const one = (rgb: readonly number[]) => packColors(Float32Array.from(rgb), 1)[0]!;
  return {
    edges: d.edges,
    radii: d.radii,
    colors: packColors(d.colors, d.n),
    edgeColors: packColors(d.edgeColors, d.edges.length / 2),
    pathColors: packColors(Float32Array.from(d.paths.flatMap((p) => [...p.color])), d.paths.length),
    background: one(d.background),
    halfplanes: d.halfplanes.map((h) => ({ px: h.px, py: h.py, nx: h.nx, ny: h.ny, color: one(h.color) })),
  };
}

/** One picture: the layer's size (device pixels), where the scene lands in it, and what is in it. */
export interface PaintJob {
  width: number;
  height: number;
  tf: PixelTransform;
  /** Device pixels per CSS pixel. */
  dpr: number;
  /** The thinnest disc, device pixels. */
  minRadiusPx: number;
  /** Positions (2N float32, scene units) and the paths' line strips (2K each). */
  xy: Float32Array;
  paths: Float32Array[];
  edges: boolean;
  discs: boolean;
  /** The background and halfplanes under it (kept from the last picture while the view stays), else transparent. */
  opaque: boolean;
}

export class Painter {
  readonly layer = new PixelLayer();
  private scene: PaintScene | null = null;
  /** The background and halfplanes, for the scene and view key they were painted for. */
  private backdrop = new Uint32Array(0);
  private backdropOf: PaintScene | null = null;
  private backdropKey = "";

  setScene(scene: PaintScene): void {
    this.scene = scene;
  }

  /**
   * The layer at the job's size with, in this order: with `opaque` the
   * background and halfplanes, else transparency; the paths; thin edges;
   * small discs. Nothing of a scene before `setScene`.
   */
  paint(job: PaintJob): PixelLayer {
    const layer = this.layer;
    if (layer.width !== job.width || layer.height !== job.height) {
      layer.resize(job.width, job.height);
      this.backdropOf = null;
    }
    const scene = this.scene;
    if (!scene) {
      layer.clear(0);
      return layer;
    }
    if (job.opaque) this.paintBackdrop(scene, job);
    else layer.clear(0);
    job.paths.forEach((points, k) => {
      const count = points.length >> 1;
      const color = scene.pathColors[k] ?? 0xff000000; // opaque black, as WebGL draws a path without one
      layer.lines(points, stripEdges(count), new Uint32Array(Math.max(0, count - 1)).fill(color), job.tf);
    });
    if (job.edges) layer.lines(job.xy, scene.edges, scene.edgeColors, job.tf);
    if (job.discs) layer.discs(job.xy, scene.radii, scene.colors, job.minRadiusPx, job.tf);
    return layer;
  }

  /** The background and halfplanes into the layer: painted again only when the scene or the view changed. */
  private paintBackdrop(scene: PaintScene, job: PaintJob): void {
    const layer = this.layer;
    const { tf, dpr } = job;
    const key = `${tf.ox}|${tf.oy}|${tf.s}|${layer.width}|${layer.height}|${dpr}`;
    if (this.backdropOf === scene && this.backdropKey === key) {
      layer.pixels.set(this.backdrop);
      return;
    }
    layer.clear(scene.background);
    for (const h of scene.halfplanes) layer.halfplane(h.px, h.py, h.nx, h.ny, h.color, HALFPLANE_TINT, HALFPLANE_LINE_PX * dpr, tf);
    this.backdrop = layer.pixels.slice();
    this.backdropOf = scene;
    this.backdropKey = key;
  }
}

/** What the page sends the painting worker. */
export type PaintRequest =
  | { type: "scene"; version: number; scene: PaintScene }
  /** `pixels`: memory for the answer (moved here), or null for new memory; `job.xy`'s memory is moved here too. */
  | { type: "paint"; id: number; version: number; job: PaintJob; pixels: ArrayBuffer | null };

/**
 * What the worker answers a "paint" with: the picture's premultiplied RGBA8 pixels, rows
 * from the top, and the memory of the job's positions (moved back, for the next job).
 */
export interface PaintReply {
  type: "painted";
  id: number;
  version: number;
  width: number;
  height: number;
  pixels: ArrayBuffer;
  xy: ArrayBuffer;
}

/**
 * The worker's side of a request (everything but the messaging, so that it can be
 * tested without a worker): a scene is kept, a job is painted into the memory that came
 * with it (when its size matches; else into new memory) to be moved back.
 */
export function answer(painter: Painter, request: PaintRequest): PaintReply | null {
  switch (request.type) {
    case "scene":
      painter.setScene(request.scene);
      return null;
    case "paint": {
      const { width, height, xy } = request.job;
      const bytes = 4 * width * height;
      const pixels = request.pixels && request.pixels.byteLength === bytes ? request.pixels : new ArrayBuffer(bytes);
      painter.layer.use(pixels, width, height);
      painter.paint(request.job);
      return { type: "painted", id: request.id, version: request.version, width, height, pixels, xy: xy.buffer as ArrayBuffer };
    }
    default: {
      const unknown: never = request;
      throw new Error(`unknown paint request ${JSON.stringify(unknown)}`);
    }
  }
}

/** What `OffThreadPainter` needs of a worker (a fake in tests). */
export interface PaintPort {
  postMessage(message: PaintRequest, transfer: Transferable[]): void;
  onmessage: ((event: MessageEvent<PaintReply>) => void) | null;
}

/**
 * The page's side of the painting worker. One picture is painted at a time: a
 * picture asked for while one is being painted waits, and a newer one replaces
 * it (the newest frame is what should be seen). A picture painted for an older
 * scene, or asked for before `cancel` (a picture painted on the main thread
 * since, which must not be covered by an older one), is not shown.
 */
export class OffThreadPainter<Tag> {
  private version = 0;
  private nextId = 1;
  /** The oldest id still to be shown: answers to requests before it are dropped. */
  private firstShown = 1;
  private busy = false;
  private waiting: { job: PaintJob; tag: Tag } | null = null;
  /** Memory back from the worker for the next picture's pixels and positions. */
  private spare: ArrayBuffer | null = null;
  private spareXy: ArrayBuffer | null = null;
  private readonly tags = new Map<number, Tag>();

  /** `show` puts an answer's pixels on the screen (synchronously: the memory is reused after it returns). */
  constructor(
    private readonly port: PaintPort,
    private readonly show: (pixels: ArrayBuffer, width: number, height: number, tag: Tag) => void,
  ) {
    port.onmessage = (event) => this.answered(event.data);
  }

  /** Whether a picture is being painted. */
  get painting(): boolean {
    return this.busy;
  }

  setScene(scene: PaintScene): void {
    this.version++;
    this.waiting = null;
    this.port.postMessage({ type: "scene", version: this.version, scene }, []);
  }

  /** Paint `job` (its positions and paths are copied, so the caller's arrays stay the caller's). */
  request(job: PaintJob, tag: Tag): void {
    if (this.busy) {
      this.waiting = { job, tag };
      return;
    }
    this.send(job, tag);
  }

  /** Drop every picture asked for so far (one was drawn on the main thread). */
  cancel(): void {
    this.firstShown = this.nextId;
    this.waiting = null;
  }

  private send(job: PaintJob, tag: Tag): void {
    const id = this.nextId++;
    // The positions into the memory the last job's came back in (no 0.8 MB allocation a frame).
    const spareXy = this.spareXy;
    this.spareXy = null;
    const xy = spareXy && spareXy.byteLength === job.xy.byteLength ? new Float32Array(spareXy) : new Float32Array(job.xy.length);
    xy.set(job.xy);
    const paths = job.paths.map((p) => p.slice());
    const pixels = this.spare;
    this.spare = null;
    this.tags.set(id, tag);
    this.busy = true;
    const transfer: Transferable[] = [xy.buffer, ...paths.map((p) => p.buffer)];
    if (pixels) transfer.push(pixels);
    this.port.postMessage({ type: "paint", id, version: this.version, job: { ...job, xy, paths }, pixels }, transfer);
  }

  private answered(reply: PaintReply): void {
    this.busy = false;
    const tag = this.tags.get(reply.id);
    this.tags.delete(reply.id);
    if (reply.version === this.version && reply.id >= this.firstShown && tag !== undefined) {
      this.show(reply.pixels, reply.width, reply.height, tag);
    }
    this.spare = reply.pixels;
    this.spareXy = reply.xy;
    const next = this.waiting;
    this.waiting = null;
    if (next) this.send(next.job, next.tag);
  }
}
