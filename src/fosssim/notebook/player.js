// The browser side of fosssim's notebook player (an anywidget ES module, no imports).
// Frames come from the kernel on request (custom messages with two binary buffers:
// float32 positions, count x 2N, and float64 t, kinetic, potential, count x 3); they
// are kept here, so scrubbing never asks again. Play shows one frame per animation
// frame, asking for the next ones ahead of the playhead.

const AHEAD = 120; // frames asked for ahead of the playhead
const CSS = `
.fosssim-player { font: 12px system-ui, sans-serif; display: inline-block; }
.fosssim-player canvas { display: block; border: 1px solid #ccc; }
.fosssim-player .row { display: flex; gap: 8px; align-items: center; margin: 4px 0; }
.fosssim-player input[type=range] { flex: 1; }
.fosssim-player .readout { font-variant-numeric: tabular-nums; min-width: 11em; }
.fosssim-player .error { color: #b00; }
`;

function floats(view, Type) {
  // Buffers may arrive at any byte offset: copy into an aligned array.
  const b = view instanceof ArrayBuffer ? view : view.buffer.slice(view.byteOffset, view.byteOffset + view.byteLength);
  return new Type(b);
}

function render({ model, el }) {
  const style = document.createElement("style");
  style.textContent = CSS;
  const root = document.createElement("div");
  root.className = "fosssim-player";
  const title = document.createElement("div");
  title.textContent = model.get("title");
  const canvas = document.createElement("canvas");
  canvas.className = "scene";
  const controls = document.createElement("div");
  controls.className = "row";
  const play = document.createElement("button");
  play.className = "play";
  play.textContent = "▶ Play";
  const slider = document.createElement("input");
  slider.type = "range";
  slider.min = "0";
  slider.max = "0";
  slider.value = "0";
  slider.className = "scrub";
  const readout = document.createElement("span");
  readout.className = "readout";
  controls.append(play, slider, readout);
  const plot = document.createElement("canvas");
  plot.className = "energy";
  const error = document.createElement("div");
  error.className = "error";
  root.append(style, title, canvas, controls, plot, error);
  el.appendChild(root);

  const d = model.get("drawing");
  const n = d.n;
  const W = model.get("width");
  const H = model.get("height");
  const dpr = window.devicePixelRatio || 1;
  canvas.width = W * dpr;
  canvas.height = H * dpr;
  canvas.style.width = `${W}px`;
  canvas.style.height = `${H}px`;
  plot.width = W * dpr;
  plot.height = 120 * dpr;
  plot.style.width = `${W}px`;
  plot.style.height = "120px";
  const ctx = canvas.getContext("2d");
  const pctx = plot.getContext("2d");

  const positions = []; // Float32Array(2N) per frame
  const t = [];
  const kinetic = [];
  const potential = [];
  let received = 0; // frames 0..received-1 are here
  let inFlight = false; // a request is on its way: one at a time
  let frame = 0; // the playhead
  let playing = false;
  let raf = 0;

  function total() {
    return model.get("num_frames");
  }

  function ask(upto) {
    upto = Math.min(upto, total());
    if (inFlight || upto <= received) return;
    inFlight = true;
    model.send({ type: "frames", from: received, to: upto });
  }

  function onMessage(msg, buffers) {
    if (!msg || msg.type !== "frames") return;
    const pos = floats(buffers[0], Float32Array);
    const sc = floats(buffers[1], Float64Array);
    for (let k = 0; k < msg.count; k++) {
      const i = msg.from + k;
      positions[i] = pos.subarray(2 * n * k, 2 * n * (k + 1));
      t[i] = sc[3 * k];
      kinetic[i] = sc[3 * k + 1];
      potential[i] = sc[3 * k + 2];
    }
    while (received < positions.length && positions[received] !== undefined) received++;
    inFlight = false;
    error.textContent = msg.error ? `The run stopped: ${msg.error}` : "";
    slider.max = String(Math.max(0, received - 1));
    draw();
  }
  model.on("msg:custom", onMessage);

  // world -> canvas pixels
  const view = d.view;
  function scale() {
    return (Math.min(W, H) / 2 / view.half) * dpr;
  }
  function sx(x) {
    return (x - view.cx) * scale() + (W * dpr) / 2;
  }
  function sy(y) {
    return (H * dpr) / 2 - (y - view.cy) * scale();
  }

  function drawScene() {
    ctx.fillStyle = d.background;
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    const x = positions[frame];
    if (!x) return;
    for (const [px, py, nx, ny, color] of d.halfplanes) {
      // the solid side: a big quad behind the line, opposite the normal
      const L = 1e4 * view.half;
      const tx = -ny;
      const ty = nx;
      ctx.fillStyle = color;
      ctx.beginPath();
      ctx.moveTo(sx(px + L * tx), sy(py + L * ty));
      ctx.lineTo(sx(px - L * tx), sy(py - L * ty));
      ctx.lineTo(sx(px - L * tx - L * nx), sy(py - L * ty - L * ny));
      ctx.lineTo(sx(px + L * tx - L * nx), sy(py + L * ty - L * ny));
      ctx.fill();
    }
    ctx.lineWidth = Math.max(1, dpr);
    d.edges.forEach(([i, j], k) => {
      ctx.strokeStyle = d.edge_colors[k];
      ctx.beginPath();
      ctx.moveTo(sx(x[2 * i]), sy(x[2 * i + 1]));
      ctx.lineTo(sx(x[2 * j]), sy(x[2 * j + 1]));
      ctx.stroke();
    });
    const s = scale();
    for (let i = 0; i < n; i++) {
      ctx.fillStyle = d.colors[i];
      ctx.beginPath();
      ctx.arc(sx(x[2 * i]), sy(x[2 * i + 1]), Math.max(1.5 * dpr, d.radii[i] * s), 0, 2 * Math.PI);
      ctx.fill();
    }
  }

  function drawPlot() {
    const w = plot.width;
    const h = plot.height;
    pctx.fillStyle = "#fff";
    pctx.fillRect(0, 0, w, h);
    if (received === 0) return;
    let lo = Infinity;
    let hi = -Infinity;
    for (let k = 0; k < received; k++) {
      for (const e of [kinetic[k], potential[k], kinetic[k] + potential[k]]) {
        if (Number.isFinite(e)) {
          lo = Math.min(lo, e);
          hi = Math.max(hi, e);
        }
      }
    }
    if (!(hi > lo)) {
      hi = lo + 1;
      lo -= 1;
    }
    const tEnd = (total() - 1) * model.get("dt") * model.get("steps_per_frame") || 1;
    const t0 = t[0] ?? 0;
    const px = (tt) => ((tt - t0) / tEnd) * (w - 8 * dpr) + 4 * dpr;
    const py = (e) => h - 14 * dpr - ((e - lo) / (hi - lo)) * (h - 28 * dpr);
    const series = [
      ["kinetic", "#2e86de", (k) => kinetic[k]],
      ["potential", "#27ae60", (k) => potential[k]],
      ["total", "#222", (k) => kinetic[k] + potential[k]],
    ];
    pctx.lineWidth = dpr;
    series.forEach(([name, color, value], s) => {
      pctx.strokeStyle = color;
      pctx.beginPath();
      for (let k = 0; k < received; k++) {
        const e = value(k);
        if (!Number.isFinite(e)) break;
        if (k === 0) pctx.moveTo(px(t[k]), py(e));
        else pctx.lineTo(px(t[k]), py(e));
      }
      pctx.stroke();
      pctx.fillStyle = color;
      pctx.font = `${10 * dpr}px sans-serif`;
      pctx.fillText(name, 6 * dpr + s * 60 * dpr, 11 * dpr);
    });
    pctx.strokeStyle = "#c00";
    pctx.beginPath();
    pctx.moveTo(px(t[frame] ?? t0), 0);
    pctx.lineTo(px(t[frame] ?? t0), h);
    pctx.stroke();
    pctx.fillStyle = "#555";
    pctx.fillText(`energy ${lo.toPrecision(4)} .. ${hi.toPrecision(4)}`, w - 180 * dpr, h - 3 * dpr);
  }

  function draw() {
    drawScene();
    drawPlot();
    const tt = t[frame];
    readout.textContent = tt === undefined ? "t = …" : `t = ${tt.toFixed(3)} s (frame ${frame} of ${total() - 1})`;
    root.dataset.frame = String(frame);
    root.dataset.t = tt === undefined ? "" : String(tt);
    root.dataset.received = String(received);
    slider.value = String(frame);
  }

  function setPlaying(on) {
    playing = on;
    play.textContent = on ? "⏸ Pause" : "▶ Play";
    root.dataset.playing = String(on);
    if (on && !raf) raf = requestAnimationFrame(tick);
  }

  function tick() {
    raf = 0;
    if (!playing) return;
    if (frame + 1 < received) {
      frame++;
      draw();
    } else if (received >= total()) {
      setPlaying(false); // the end of the run
      return;
    }
    if (received - frame < AHEAD / 2) ask(received + AHEAD);
    raf = requestAnimationFrame(tick);
  }

  play.addEventListener("click", () => {
    if (!playing && frame >= total() - 1) frame = 0; // at the end: play again from the start
    setPlaying(!playing);
  });
  slider.addEventListener("input", () => {
    setPlaying(false);
    frame = Math.min(Number(slider.value), received - 1);
    draw();
  });

  draw();
  ask(AHEAD);
  return () => {
    playing = false;
    if (raf) cancelAnimationFrame(raf);
    model.off("msg:custom", onMessage);
  };
}

export default { render };
