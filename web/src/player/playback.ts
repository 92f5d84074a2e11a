/**
 * The playhead: which stored frame is shown, and what play, pause, step,
 * reset and scrubbing mean, given that the server computes new frames and the
 * page keeps every one it received.
 *
 * - At the newest frame, playing asks the server for more and follows them.
 * - Scrubbed back, playing replays stored frames at the chosen speed, and
 *   asks the server to go on once it reaches the newest one.
 * - Stepping moves one stored frame forward, or asks the server for one step.
 */

import type { ClientMessage } from "../protocol";

export const SPEEDS = [0.1, 0.25, 0.5, 1, 2, 5, 10] as const;

/** What the server is asked for at a speed: 1x = 60 frames per second of 1 step each. */
export function speedMessages(speed: number): { stepsPerFrame: number; fps: number } {
  if (speed >= 1) return { stepsPerFrame: Math.round(speed), fps: 60 };
  return { stepsPerFrame: 1, fps: Math.max(0.1, 60 * speed) };
}

/** What the playhead needs of the frame store. */
export interface StoredSteps {
  readonly count: number;
  stepAt(index: number): number;
  indexAtOrBefore(step: number): number;
}

export interface Sender {
  send(message: ClientMessage): void;
}

export class Playback {
  /** Index of the shown frame in the store. */
  index = 0;
  /** True when the playhead sticks to the newest frame. */
  following = true;
  /** What the user asked for. */
  playing = false;
  speed = 1;
  /**
   * Where local replay is, in simulation steps (fractional: 0.1x moves a
   * tenth of a step a frame); null until replay starts from the shown frame.
   * Kept apart from the shown frame's step so that frames stored further
   * apart than one animation frame's advance (recorded at a higher speed)
   * are still reached.
   */
  private replayStep: number | null = null;

  constructor(private readonly server: Sender) {}

  /**
   * Called once per animation frame. Local replay moves `speed` simulation
   * steps per animation frame (what the server does at that speed), whatever
   * the stride of the stored frames.
   */
  tick(frames: StoredSteps): void {
    const count = frames.count;
    if (count === 0) {
      this.index = 0;
      return;
    }
    if (this.following) {
      this.index = count - 1;
      return;
    }
    this.index = Math.min(this.index, count - 1);
    if (this.playing) {
      this.replayStep = (this.replayStep ?? frames.stepAt(this.index)) + this.speed;
      const shown = frames.indexAtOrBefore(Math.floor(this.replayStep + 1e-9));
      this.index = Math.max(this.index, Math.min(count - 1, shown));
      if (this.index >= count - 1) {
        this.following = true;
        this.replayStep = null;
        this.server.send({ type: "play" });
      }
    }
  }

  /** Play; `finished`: the run has reached its duration, so at its end play it again from the start. */
  play(count: number, finished = false): void {
    this.playing = true;
    this.replayStep = null;
    if (finished && count > 1 && this.index >= count - 1) {
      // Nothing is left to compute: replay the stored frames from the first.
      this.index = 0;
      this.following = false;
      return;
    }
    if (count === 0 || this.index >= count - 1) {
      this.following = true;
      this.server.send({ type: "play" });
    } else {
      this.following = false;
    }
  }

  pause(): void {
    this.playing = false;
    this.server.send({ type: "pause" });
  }

  toggle(count: number, finished = false): void {
    if (this.playing) this.pause();
    else this.play(count, finished);
  }

  step(count: number): void {
    if (this.playing) this.pause();
    this.replayStep = null;
    if (count > 0 && this.index < count - 1) {
      this.index++;
      this.following = this.index === count - 1;
      return;
    }
    this.following = true;
    this.server.send({ type: "step", count: 1 });
  }

  /** One stored frame back (pauses); at the first frame, nothing. */
  back(count: number): void {
    if (this.playing) this.pause();
    this.replayStep = null;
    this.index = Math.max(0, Math.min(count - 1, this.index - 1));
    this.following = count > 0 && this.index === count - 1;
  }

  reset(): void {
    this.playing = false;
    this.following = true;
    this.index = 0;
    this.replayStep = null;
    this.server.send({ type: "reset" });
  }

  /** Move the playhead to stored frame `index` (the timeline slider); pauses. */
  scrub(index: number, count: number): void {
    if (this.playing) this.pause();
    this.replayStep = null;
    this.index = Math.max(0, Math.min(count - 1, index));
    this.following = this.index === count - 1;
  }

  setSpeed(speed: number): void {
    this.speed = speed;
    const m = speedMessages(speed);
    this.server.send({ type: "speed", steps_per_frame: m.stepsPerFrame });
    this.server.send({ type: "rate", fps: m.fps });
  }

  /** A new scene was loaded: back to its first frame, playing again if it was. */
  loaded(): void {
    this.index = 0;
    this.following = true;
    this.replayStep = null;
    if (this.playing) this.server.send({ type: "play" });
  }
}
