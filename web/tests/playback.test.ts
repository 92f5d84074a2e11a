import { describe, expect, it } from "vitest";
import { Playback, speedMessages } from "../src/player/playback";
import type { ClientMessage } from "../src/protocol";

function stored(steps: number[]) {
  return {
    count: steps.length,
    stepAt: (k: number) => steps[k]!,
    indexAtOrBefore: (s: number) => steps.reduce((best, v, k) => (v <= s ? k : best), -1),
  };
}

function setup() {
  const sent: ClientMessage[] = [];
  return { sent, pb: new Playback({ send: (m) => sent.push(m) }) };
}

describe("Playback", () => {
  it("follows the newest frame while playing live", () => {
    const { pb, sent } = setup();
    pb.play(1);
    expect(sent).toEqual([{ type: "play" }]);
    pb.tick(stored([0, 1, 2]));
    expect(pb.index).toBe(2);
  });

  it("scrubbing pauses the server and shows the chosen stored frame", () => {
    const { pb, sent } = setup();
    pb.play(3);
    pb.scrub(1, 3);
    expect(sent.at(-1)).toEqual({ type: "pause" });
    pb.tick(stored([0, 1, 2, 3]));
    expect(pb.index).toBe(1);
    expect(pb.following).toBe(false);
  });

  it("replays stored frames from a scrubbed point, then asks the server to go on", () => {
    const { pb, sent } = setup();
    const frames = stored([0, 1, 2, 3]);
    pb.scrub(0, 4);
    pb.play(4);
    expect(sent).toEqual([]);
    pb.tick(frames);
    pb.tick(frames);
    expect(pb.index).toBe(2);
    pb.tick(frames);
    expect(pb.index).toBe(3);
    expect(sent).toEqual([{ type: "play" }]);
    expect(pb.following).toBe(true);
  });

  it("replays at the chosen speed in steps, whatever the stride of stored frames", () => {
    const { pb } = setup();
    const frames = stored([0, 5, 10, 15, 20, 25]);
    pb.speed = 10;
    pb.scrub(0, 6);
    pb.play(6);
    pb.tick(frames);
    expect(pb.index).toBe(2);
  });

  it("replays frames stored further apart than a frame's advance (recorded faster) at a lower speed", () => {
    // Frames of 10 steps each (recorded at 10x) replayed at 1x: one frame every 10 animation frames.
    const { pb, sent } = setup();
    const frames = stored([0, 10, 20, 30, 40]);
    pb.scrub(0, 5);
    pb.play(5);
    const shown: number[] = [];
    for (let k = 0; k < 25; k++) {
      pb.tick(frames);
      shown.push(pb.index);
    }
    expect(shown.slice(0, 9)).toEqual(Array(9).fill(0));
    expect(shown[9]).toBe(1);
    expect(shown[19]).toBe(2);
    expect(shown[24]).toBe(2);
    expect(sent.filter((m) => m.type === "play")).toEqual([]);
  });

  it("replays at 0.1x a step every ten animation frames", () => {
    const { pb } = setup();
    const frames = stored([0, 1, 2, 3]);
    pb.speed = 0.1;
    pb.scrub(0, 4);
    pb.play(4);
    const shown: number[] = [];
    for (let k = 0; k < 20; k++) {
      pb.tick(frames);
      shown.push(pb.index);
    }
    expect(shown[8]).toBe(0);
    expect(shown[9]).toBe(1);
    expect(shown[19]).toBe(2);
  });

  it("plays a finished run again from its first stored frame", () => {
    const { pb, sent } = setup();
    const frames = stored([0, 1, 2, 3]);
    pb.tick(frames); // following: at the newest frame, 3
    expect(pb.index).toBe(3);
    pb.play(4, true);
    expect(pb.index).toBe(0);
    expect(pb.following).toBe(false);
    expect(sent).toEqual([]);
    pb.tick(frames);
    expect(pb.index).toBe(1);
    // Not finished (the server has more to compute): play goes on from the newest frame.
    const other = setup();
    other.pb.tick(frames);
    other.pb.play(4, false);
    expect(other.pb.index).toBe(3);
    expect(other.sent).toEqual([{ type: "play" }]);
  });

  it("steps through stored frames, then asks the server for a step", () => {
    const { pb, sent } = setup();
    pb.scrub(0, 2);
    pb.step(2);
    expect(pb.index).toBe(1);
    expect(sent).toEqual([]);
    pb.step(2);
    expect(sent).toEqual([{ type: "step", count: 1 }]);
  });

  it("reset goes to frame 0 and tells the server", () => {
    const { pb, sent } = setup();
    pb.play(1);
    pb.reset();
    expect(pb.playing).toBe(false);
    expect(pb.index).toBe(0);
    expect(sent.at(-1)).toEqual({ type: "reset" });
  });

  it("maps 0.1x..10x onto frame rate and steps per frame", () => {
    expect(speedMessages(0.1)).toEqual({ stepsPerFrame: 1, fps: 6 });
    expect(speedMessages(1)).toEqual({ stepsPerFrame: 1, fps: 60 });
    expect(speedMessages(10)).toEqual({ stepsPerFrame: 10, fps: 60 });
  });
});
