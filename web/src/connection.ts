/**
 * The WebSocket to the server: JSON messages both ways, binary frames from the
 * server, and reconnection with back-off when the connection drops.
 *
 * The connection knows nothing of scenes or drawing; `main.ts` resends the
 * scene being edited after a reconnect (`onOpen`).
 */

import {
  FRAME_HEADER_BYTES,
  FRAME_KIND_POSITIONS,
  FRAME_KIND_POSITIONS_Q16,
  FRAME_OFFSETS,
  Q16_BOX_BYTES,
  WS_PATH,
  type ClientMessage,
  type ServerMessage,
} from "./protocol";
import { decodeFrameHeader, frameKind, type FrameHeader } from "./header";
import type { Bounds } from "./player/view";

/**
 * One decoded binary frame. `xy`: the positions (float32, length 2N; a view of the
 * message's bytes for float32 frames);
 * `strain` the strain of the scene's constant strain triangles (float32, length T, often 0);
 * `box` the box of the positions as the server sent it with a Q16 frame (null for float32
 * frames), so that nothing needs to scan a large frame for its bounds.
 */
export interface Frame extends FrameHeader {
  xy: Float32Array;
  strain: Float32Array;
  box: Bounds | null;
}

/**
 * Decode a binary frame of `n` particles and `triangles` strain values (the
 * `loaded` message's counts). Bytes after them are ignored (a later protocol
 * version may append velocities and impulses). Throws with a clear message on
 * a frame of the wrong kind or size.
 *
 * Kind FRAME_KIND_POSITIONS carries float32 positions (`xy` views the message's
 * bytes); FRAME_KIND_POSITIONS_Q16 (large scenes) 16-bit fractions of the frame's
 * box, unpacked here into `into` (2N float32: where the frame store keeps the frame,
 * see `FrameStore.nextPositions`) or, without it, into a new array.
 */
export function decodeFrame(buffer: ArrayBuffer, n: number, triangles = 0, into?: Float32Array): Frame {
  const view = new DataView(buffer);
  const kind = buffer.byteLength >= 4 ? frameKind(view) : -1;
  const q16 = kind === FRAME_KIND_POSITIONS_Q16;
  // Bytes of the positions: float32 pairs, or the box then uint16 pairs.
  const positionBytes = q16 ? Q16_BOX_BYTES + 4 * n : 8 * n;
  const need = FRAME_HEADER_BYTES + positionBytes + 4 * triangles;
  if (buffer.byteLength < need) {
    const what = triangles > 0 ? `${n} particles and ${triangles} triangles` : `${n} particles`;
    throw new Error(`frame too short: ${buffer.byteLength} bytes, expected at least ${need} for ${what}`);
  }
  if (kind !== FRAME_KIND_POSITIONS && !q16) throw new Error(`unknown frame kind ${kind}`);
  // float32 needs 4-byte alignment; the header is 48 bytes so a fresh buffer aligns.
  const xy = q16 ? unpackQ16(buffer, FRAME_OFFSETS.positions, n, into) : new Float32Array(buffer, FRAME_OFFSETS.positions, 2 * n);
  // Strain follows the positions (4-byte aligned as they are).
  const strain = new Float32Array(buffer, FRAME_OFFSETS.positions + positionBytes, triangles);
  const box = q16 ? q16Bounds(buffer, FRAME_OFFSETS.positions, n) : null;
  return { ...decodeFrameHeader(view), xy, strain, box };
}

/**
 * The 2N float32 positions of a Q16 payload at byte `offset` of `buffer`:
 * float64 x0, y0, sx, sy, then uint16 q[2N]; x = x0 + q[2i] sx, y = y0 + q[2i+1] sy
 * (worked in float64, then rounded once to float32).
 */
export function unpackQ16(buffer: ArrayBuffer, offset: number, n: number, into?: Float32Array): Float32Array {
  const box = new DataView(buffer, offset, Q16_BOX_BYTES);
  const x0 = box.getFloat64(0, true);
  const y0 = box.getFloat64(8, true);
  const sx = box.getFloat64(16, true);
  const sy = box.getFloat64(24, true);
  // The payload is little-endian, as Uint16Array reads it on every browser's platform.
  const q = new Uint16Array(buffer, offset + Q16_BOX_BYTES, 2 * n);
  if (into && into.length < 2 * n) throw new RangeError(`room for ${into.length / 2} positions, not ${n}`);
  const xy = into ?? new Float32Array(2 * n);
  for (let i = 0; i < 2 * n; i += 2) {
    xy[i] = x0 + q[i]! * sx;
    xy[i + 1] = y0 + q[i + 1]! * sy;
  }
  return xy;
}

/**
 * The box of the unpacked positions of a Q16 payload (what `unpackQ16` gives, in float32)
 * without reading them: the server maps each axis's smallest coordinate to 0 and its
 * largest to 65535. An axis whose coordinates are all equal has step 1 and every q 0;
 * only with step exactly 1 is that axis's largest q read to tell the two apart.
 */
export function q16Bounds(buffer: ArrayBuffer, offset: number, n: number): Bounds | null {
  if (n === 0) return null;
  const box = new DataView(buffer, offset, Q16_BOX_BYTES);
  const q = new Uint16Array(buffer, offset + Q16_BOX_BYTES, 2 * n);
  const [xs, ys] = [0, 1].map((axis) => {
    const x0 = box.getFloat64(8 * axis, true);
    const s = box.getFloat64(16 + 8 * axis, true);
    let top = 65535;
    if (s === 1) {
      top = 0;
      for (let i = axis; i < 2 * n; i += 2) top = Math.max(top, q[i]!);
    }
    // Rounded to float32 as the positions are: the box holds them exactly.
    return [Math.fround(x0), Math.fround(x0 + top * s)];
  }) as [[number, number], [number, number]];
  return { minX: xs[0], minY: ys[0], maxX: xs[1], maxY: ys[1] };
}

export interface ConnectionHandlers {
  onOpen(): void;
  onClose(): void;
  onMessage(message: ServerMessage): void;
  onBinary(buffer: ArrayBuffer): void;
}

/** How often the progress of a large message is reported (ms). */
const PROGRESS_MS = 100;

/** Delay before reconnect attempt `attempt` (0-based): 0.25 s doubling to 5 s. */
export function reconnectDelay(attempt: number): number {
  return Math.min(5000, 250 * 2 ** attempt);
}

export function wsUrl(location: Location): string {
  const scheme = location.protocol === "https:" ? "wss:" : "ws:";
  return `${scheme}//${location.host}${WS_PATH}`;
}

export class Connection {
  private socket: WebSocket | null = null;
  private attempt = 0;
  private timer: ReturnType<typeof setTimeout> | null = null;
  private closedByPage = false;

  constructor(
    private readonly url: string,
    private readonly handlers: ConnectionHandlers,
  ) {}

  get open(): boolean {
    return this.socket !== null && this.socket.readyState === WebSocket.OPEN;
  }

  connect(): void {
    this.closedByPage = false;
    const socket = new WebSocket(this.url);
    socket.binaryType = "arraybuffer";
    socket.onopen = () => {
      this.attempt = 0;
      this.handlers.onOpen();
    };
    socket.onmessage = (event: MessageEvent) => {
      if (typeof event.data === "string") {
        this.handlers.onMessage(JSON.parse(event.data) as ServerMessage);
      } else {
        this.handlers.onBinary(event.data as ArrayBuffer);
      }
    };
    socket.onclose = () => {
      this.socket = null;
      this.handlers.onClose();
      if (!this.closedByPage) this.scheduleReconnect();
    };
    this.socket = socket;
  }

  /**
   * Send a message; dropped (returns false) while disconnected: the page resends its state on open.
   * With `onProgress`, a large message reports how much of it has left the page,
   * `onProgress(sentBytes, totalBytes)`, every PROGRESS_MS until all of it has.
   */
  send(message: ClientMessage, onProgress?: (sent: number, total: number) => void): boolean {
    if (!this.open) return false;
    const socket = this.socket!;
    const text = JSON.stringify(message);
    const before = socket.bufferedAmount;
    socket.send(text);
    if (onProgress) {
      // UTF-8 bytes of the message: the JSON of a scene is ASCII but for its description.
      const total = new TextEncoder().encode(text).length;
      const report = () => {
        const left = Math.max(0, Math.min(total, socket.bufferedAmount - before));
        onProgress(total - left, total);
        return left === 0 || socket.readyState !== WebSocket.OPEN;
      };
      if (!report()) {
        const timer = setInterval(() => {
          if (report()) clearInterval(timer);
        }, PROGRESS_MS);
      }
    }
    return true;
  }

  /** Drop the socket as a network failure would (it reconnects); for tests of reconnection. */
  drop(): void {
    this.socket?.close(4000, "dropped");
  }

  close(): void {
    this.closedByPage = true;
    if (this.timer !== null) clearTimeout(this.timer);
    this.socket?.close();
  }

  private scheduleReconnect(): void {
    const delay = reconnectDelay(this.attempt++);
    this.timer = setTimeout(() => {
      this.timer = null;
      this.connect();
    }, delay);
  }
}
