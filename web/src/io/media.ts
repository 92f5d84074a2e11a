/**
 * Pictures and films of the player: the current view as PNG, the run as WebM
 * (the canvas's stream through MediaRecorder, while it plays) or as an
 * animated GIF (every stored frame drawn again and encoded with gifenc).
 */

import fixWebmDuration from "fix-webm-duration";
import { GIFEncoder, applyPalette, quantize } from "gifenc";

export function canvasPng(canvas: HTMLCanvasElement): Promise<Blob> {
  return new Promise((resolve, reject) => canvas.toBlob((b) => (b ? resolve(b) : reject(new Error("the canvas could not be encoded as PNG"))), "image/png"));
}

/** Records the canvas while it plays; `stop()` gives the WebM. */
export class WebmRecorder {
  private readonly recorder: MediaRecorder;
  private readonly chunks: Blob[] = [];
  private readonly done: Promise<Blob>;

  constructor(canvas: HTMLCanvasElement, fps = 60) {
    const stream = canvas.captureStream(fps);
    const type = ["video/webm;codecs=vp9", "video/webm;codecs=vp8", "video/webm"].find((t) => MediaRecorder.isTypeSupported(t));
    if (!type) throw new Error("this browser cannot record WebM");
    this.recorder = new MediaRecorder(stream, { mimeType: type, videoBitsPerSecond: 8_000_000 });
    this.recorder.ondataavailable = (e) => {
      if (e.data.size > 0) this.chunks.push(e.data);
    };
    this.done = new Promise((resolve) => {
      this.recorder.onstop = () => {
        // MediaRecorder writes no duration into the file, so players could not seek in it.
        const film = new Blob(this.chunks, { type: "video/webm" });
        fixWebmDuration(film, performance.now() - this.started, { logger: false }).then(resolve, () => resolve(film));
      };
    });
    this.recorder.start(250);
    this.started = performance.now();
  }

  private started = 0;

  stop(): Promise<Blob> {
    this.recorder.stop();
    return this.done;
  }
}

/** Stored frames to put in a GIF of at most `maxFrames`: evenly spaced, always the last. */
export function gifFrameIndices(count: number, maxFrames: number): number[] {
  if (count <= 0) return [];
  const stride = Math.max(1, Math.ceil(count / maxFrames));
  const out: number[] = [];
  for (let k = 0; k < count; k += stride) out.push(k);
  if (out[out.length - 1] !== count - 1) out.push(count - 1);
  return out;
}

/**
 * An animated GIF of the stored frames. `drawFrame(k)` draws stored frame k
 * on `source`; frames are scaled to at most `maxSide` pixels.
 */
export async function recordGif(source: HTMLCanvasElement, count: number, drawFrame: (k: number) => void, opts: { maxFrames?: number; maxSide?: number; delayMs?: number; onProgress?: (done: number, total: number) => void } = {}): Promise<Blob> {
  const indices = gifFrameIndices(count, opts.maxFrames ?? 300);
  const scale = Math.min(1, (opts.maxSide ?? 480) / Math.max(source.width, source.height));
  const w = Math.max(1, Math.round(source.width * scale));
  const h = Math.max(1, Math.round(source.height * scale));
  const small = document.createElement("canvas");
  small.width = w;
  small.height = h;
  const ctx = small.getContext("2d", { willReadFrequently: true })!;
  const gif = GIFEncoder();
  for (const [n, k] of indices.entries()) {
    drawFrame(k);
    ctx.drawImage(source, 0, 0, w, h);
    const { data } = ctx.getImageData(0, 0, w, h);
    const palette = quantize(data, 256);
    gif.writeFrame(applyPalette(data, palette), w, h, { palette, delay: opts.delayMs ?? 33 });
    if (n % 10 === 0) {
      opts.onProgress?.(n, indices.length);
      await new Promise((r) => setTimeout(r, 0));
    }
  }
  gif.finish();
  return new Blob([gif.bytes() as BlobPart], { type: "image/gif" });
}
