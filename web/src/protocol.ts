// GENERATED from src/fosssim/server/protocol.py by scripts/gen_protocol.py. Do not edit:
// change the Python models and run `python scripts/gen_protocol.py`.
/* eslint-disable */

// ---- binary frame layout and limits

export const WS_PATH = "/ws";
export const FRAME_KIND_POSITIONS = 1;
export const FRAME_KIND_FLUID = 2;
export const FLUID_LAYERS = ["dye", "u", "v", "pressure"];
export const FRAME_HEADER_BYTES = 48;
export const FRAME_OFFSETS = {
  kind: 0,
  step: 4,
  t: 8,
  kinetic: 16,
  potential: 24,
  momentum_x: 32,
  momentum_y: 40,
  positions: 48,
} as const;
export const STEPS_PER_FRAME_MAX = 1000;
export const STEP_COUNT_MAX = 100000;
export const RATE_MIN = 0.1;
export const RATE_MAX = 240.0;
export const RATE_DEFAULT = 60.0;
export const MESH_SHAPES = ["rectangle", "disc", "polygon", "rod"];
export const MESH_SIDES = ["left", "right", "top", "bottom"];
export const CODE_MAX_CHARS = 200000;
export const CODE_SUFFIX = ".py";

// ---- models

/** Finite-difference checks of every force's gradient and Hessians at the current state. */
export interface CheckDerivativesMessage {
  type: "check_derivatives";
  /** echoed in the answer (derivatives or code_error) */
  id: number;
}

/** The user's code failed or hit a limit; frames sent before it are kept. */
export interface CodeErrorMessage {
  type: "code_error";
  /** the `code` or `check_derivatives` message this answers; null for a failure while stepping or loading a scene */
  id: number | null;
  problem: CodeProblem;
}

/** ``GET /api/code/{name}``, and the body of ``PUT /api/code/{name}``. */
export interface CodeFile {
  name: string;
  source: string;
  /** PUT: replace a file of that name (else 412) */
  overwrite: boolean;
}

/** ``GET /api/code``: the workspace's .py files. */
export interface CodeFilesResponse {
  files: string[];
}

/** The user's module ran; what it added (the builder offers its forces). */
export interface CodeLoadedMessage {
  type: "code_loaded";
  /** the `code` message this answers */
  id: number;
  /** the force types the code defines */
  forces: ForceType[];
  /** the integrator names the code defines */
  integrators: string[];
  /** built-in names the code replaces */
  replaced: string[];
  /** every integrator the session now knows */
  all_integrators: string[];
}

/**
 * Run the user's module in this session's sandbox, in place of the last one.
 *
 * Its forces and integrators join the built-ins (and replace those of the same name);
 * the session's scene is loaded again with them and starts from frame 0, playing if it
 * was. An empty ``source`` goes back to the built-ins. Answered by ``code_loaded``, or
 * by ``code_error`` with the previous code and scene left running.
 */
export interface CodeMessage {
  type: "code";
  source: string;
  /** the name tracebacks give the module */
  filename: string;
  /** echoed in the answer (code_loaded or code_error) */
  id: number;
}

/** What went wrong in the user's code, or which limit it hit. */
export interface CodeProblem {
  /** e.g. "ZeroDivisionError: division by zero", or the limit's text */
  message: string;
  /** 1-based line in the user's module */
  line: number | null;
  /** 1-based column, for syntax errors */
  column: number | null;
  /** innermost last */
  traceback: TracebackEntry[];
  limit: "time" | "memory" | "processes" | "file size" | "files" | "network" | "crash" | null;
  /** what was running: 'loading the code', 'step 12', ... */
  during: string;
}

/** One entry where a force's derivative disagrees with its finite difference. */
export interface DerivativeProblem {
  /** the force type (XML name) */
  force: string;
  /** the instance, counted within its type in file order */
  instance: number;
  quantity: "gradient" | "hess_x" | "hess_v";
  /** degree of freedom: particle row // 2, x if even, y if odd */
  row: number;
  /** for Hessians, the column's degree of freedom */
  col: number | null;
  /** the finite difference (null: not finite) */
  expected: number | null;
  /** what the code computed (null: not finite) */
  got: number | null;
  /** |got - expected| relative to the instance's own scale; null where a value is not finite */
  error: number | null;
}

/** The result of ``check_derivatives``. */
export interface DerivativesMessage {
  type: "derivatives";
  /** the `check_derivatives` message this answers */
  id: number;
  ok: boolean;
  /** one line per force type: what was checked */
  checked: string[];
  /** the worst entries first */
  problems: DerivativeProblem[];
}

/** Something failed (the simulation, or a message the server could not read). */
export interface ErrorMessage {
  type: "error";
  message: string;
}

/** ``POST /api/export``: answered with the file's text. */
export interface ExportRequest {
  /** SceneJSON; validated by the server */
  scene: Scene;
  format: "xml" | "json";
  /** force types of the user's code (as in `code_loaded`), accepted as known types: their declared parameters are checked, their own rules in the worker */
  forces: ForceType[];
}

/** A stable-fluids scene was loaded: frame 0 (kind FRAME_KIND_FLUID) follows. */
export interface FluidLoadedMessage {
  type: "fluid_loaded";
  scene: FluidScene;
  /** cells per side; frames carry N x N values per layer */
  n: number;
  dt: number;
  /** steps of the scene's duration */
  num_steps: number;
}

/** A force the scene builder can add (``fosssim.Force.describe()``). */
export interface ForceType {
  type: string;
  description: string;
  params: ParamInfo[];
  has_energy: boolean;
  has_hess_x: boolean;
  has_hess_v: boolean;
}

/** ``GET /api/info``. */
export interface InfoResponse {
  version: string;
  workspace: string | null;
  forces: ForceType[];
  integrators: string[];
  collision_types: string[];
  /** the module the code editor starts with */
  code_stub: string;
  sandbox: SandboxInfo;
}

/** Replace the session's scene (paused at frame 0), or get ``problems`` and keep the old one. */
export interface LoadMessage {
  type: "load";
  /** SceneJSON; validated by the server */
  scene: Scene;
}

/** A scene was loaded: frame 0 follows as a binary frame. */
export interface LoadedMessage {
  type: "loaded";
  scene: Scene;
  /** number of particles */
  n: number;
  dt: number;
  /** steps of the scene's duration */
  num_steps: number;
  edges: [number, number][];
  /** particles of each constant strain triangle, in the order of the strain values appended to every frame */
  triangles: [number, number, number][];
}

/**
 * ``POST /api/mesh``: an elastic body made by ``fosssim.mesh``.
 *
 * Only the fields of ``shape`` are used: rectangle (width, height, nx, ny),
 * disc (radius, rings), polygon (points, spacing), rod (points, segments,
 * stretch, bend). Sheets use youngsmodulus, poissonratio and density (mass per
 * area); rods use density as mass per length. The body is moved by (cx, cy);
 * ``fixed`` names sides of its bounding box whose particles are held still.
 */
export interface MeshRequest {
  shape: "rectangle" | "disc" | "polygon" | "rod";
  width: number;
  height: number;
  nx: number;
  ny: number;
  radius: number;
  rings: number;
  points: [number, number][];
  spacing: number;
  segments: number | null;
  youngsmodulus: number;
  poissonratio: number;
  density: number;
  stretch: number;
  bend: number;
  cx: number;
  cy: number;
  fixed: ("left" | "right" | "top" | "bottom")[];
}

/** The body as a scene (no gravity, implicit Euler): the page appends its parts. */
export interface MeshResponse {
  scene: Scene;
}

/**
 * ``POST /api/open``: a workspace scene read with the user's force types known.
 *
 * (``GET /api/scenes/{name}`` reads with the built-ins only.) Answered as that GET.
 */
export interface OpenRequest {
  name: string;
  /** force types of the user's code (as in `code_loaded`), accepted as known types: their declared parameters are checked, their own rules in the worker */
  forces: ForceType[];
}

/** What the user's code printed (stdout and stderr), in order. */
export interface OutputMessage {
  type: "output";
  text: string;
}

/**
 * Stable fluids: add dye and push the fluid in a disc (fractions of the box, y down).
 *
 * The amounts fall off linearly to the disc's edge; while paused, a frame answers.
 */
export interface PaintMessage {
  type: "paint";
  x: number;
  y: number;
  radius: number;
  /** density added at the centre */
  dye: number;
  /** velocity added, rightwards */
  du: number;
  /** velocity added, downwards */
  dv: number;
}

/** One parameter of a force type (``fosssim.Param.describe()``). */
export interface ParamInfo {
  name: string;
  kind: "float" | "int" | "particle" | "edge" | "bool";
  required: boolean;
  default: number | null;
  rule: "any" | "positive" | "nonnegative" | "below_one";
  doc: string;
}

/** ``POST /api/parse``: a file the user picked or dropped. */
export interface ParseRequest {
  text: string;
  format: "xml" | "json";
  filename: string;
  /** force types of the user's code (as in `code_loaded`), accepted as known types: their declared parameters are checked, their own rules in the worker */
  forces: ForceType[];
}

export interface ParseResponse {
  scene: Scene;
}

export interface PauseMessage {
  type: "pause";
}

export interface PlayMessage {
  type: "play";
}

/** One thing wrong with a scene (``fosssim.scene.Problem``, without the file name). */
export interface Problem {
  kind: string;
  index: number | null;
  attribute: string | null;
  message: string;
  line: number | null;
}

/** A ``load`` was refused; the previous scene goes on as it was. */
export interface ProblemsMessage {
  type: "problems";
  problems: Problem[];
}

/** Any 4xx answer about a scene: what is wrong and where. */
export interface ProblemsResponse {
  problems: Problem[];
}

/** Frames sent per second while playing. */
export interface RateMessage {
  type: "rate";
  fps: number;
}

/** Back to frame 0 of the current scene, paused. */
export interface ResetMessage {
  type: "reset";
}

/** How users' code is run (``fosssim.sandbox.describe()``), as ``fosssim serve`` reports it. */
export interface SandboxInfo {
  /** users' code runs in sandboxed worker processes */
  enabled: boolean;
  /** the protections in force, one line each */
  layers: string[];
  /** protections this machine cannot give, with what is used instead */
  missing: string[];
}

/** ``PUT /api/scenes/{name}``. */
export interface SaveRequest {
  /** SceneJSON; validated by the server */
  scene: Scene;
  format: "xml" | "json";
  /** replace a file of that name; without it an existing file is kept and the answer is 412 */
  overwrite: boolean;
  /** force types of the user's code (as in `code_loaded`), accepted as known types: their declared parameters are checked, their own rules in the worker */
  forces: ForceType[];
  /** the version of the file the scene was opened from: if the file has changed since, it is kept and the answer is 409 */
  base_version: string | null;
}

export interface SaveResponse {
  name: string;
  /** the saved file's version */
  version: string | null;
}

/** ``GET /api/scenes/{name}``. */
export interface SceneResponse {
  name: string;
  scene: Scene;
  /** of a workspace file: what it held when read (a hash of its bytes), to send back as a save's base_version */
  version: string | null;
}

export interface SceneSummary {
  name: string;
  title: string;
  source: "demo" | "workspace";
}

/** ``GET /api/scenes``: the demos, then the workspace's .xml/.json files. */
export interface ScenesResponse {
  scenes: SceneSummary[];
}

/** Simulation steps taken per frame sent while playing. */
export interface SpeedMessage {
  type: "speed";
  steps_per_frame: number;
}

/** Sent after play, pause, reset and when playing stops by itself. */
export interface StateMessage {
  type: "state";
  playing: boolean;
  step: number;
}

/** Take ``count`` steps (while paused), sending one frame per step. */
export interface StepMessage {
  type: "step";
  count: number;
}

/** One frame of the user's code in a traceback (frames of fosssim itself are cut). */
export interface TracebackEntry {
  line: number;
  function: string;
  /** the source line */
  text: string;
}

/** Collision handling. Defaults depend on the type (see ``Collision.defaults``). */
export interface Collision {
  type: string;
  COR: number;
  k: number;
  thickness: number;
  maxiters: number;
}

export interface Color {
  r: number;
  g: number;
  b: number;
}

/** Dye present at t = 0: ``amount`` (density units) in a disc of ``radius`` (box fractions). */
export interface DyeBlob {
  x: number;
  y: number;
  radius: number;
  amount: number;
}

/** A segment between particles ``i`` and ``j``, drawn (and collided) as a capsule. */
export interface Edge {
  i: number;
  j: number;
  radius: number;
}

/** A stable-fluids scene with every default filled in. */
export interface FluidScene {
  simtype: "stable-fluids";
  description: string;
  duration: number;
  /** <velocityfieldpattern code=...> */
  pattern: number;
  /** <diffusion diff=...>: of the dye only */
  diff: number;
  /** <viscosity visc=...>: of the velocity */
  visc: number;
  advect: boolean;
  project: boolean;
  /** cells per side */
  n: number;
  dt: number;
  /** Gauss-Seidel sweeps per solve */
  iterations: number;
  /** vorticity confinement strength; 0 = off */
  vorticity: number;
  dye: DyeBlob[];
  sources: FluidSource[];
}

/**
 * A source acting at every step in a disc of ``radius`` (box fractions) around (x, y).
 *
 * ``dye``: density added per second to each cell in the disc; ``u``, ``v``:
 * velocity added per second (an acceleration, in the units of the velocity
 * field) to the faces in the disc, u rightwards and v downwards.
 */
export interface FluidSource {
  x: number;
  y: number;
  radius: number;
  dye: number;
  u: number;
  v: number;
}

/**
 * One force instance: ``type`` is its XML element name; its parameters follow.
 *
 * The parameters (``edge``, ``k``, ``l0``...) are those the catalogue
 * declares for the type; they are validated by :func:`check`, not here, so
 * that forces registered at run time need no schema change.
 */
export interface ForceSpec {
  type: string;
  [key: string]: unknown;
}

/** The solid side of the line through (px, py) opposite to the normal (nx, ny). */
export interface Halfplane {
  px: number;
  py: number;
  nx: number;
  ny: number;
}

export interface IndexedColor {
  i: number;
  r: number;
  g: number;
  b: number;
}

export interface Integrator {
  type: string;
  dt: number;
}

/** One point mass. Position/velocity in scene units, mass > 0. */
export interface Particle {
  m: number;
  px: number;
  py: number;
  vx: number;
  vy: number;
  fixed: boolean;
  radius: number;
}

export interface ParticlePath {
  i: number;
  duration: number;
  r: number;
  g: number;
  b: number;
}

/** A whole scene, with every default filled in. */
export interface Scene {
  description: string;
  simtype: string;
  duration: number;
  integrator: Integrator;
  maxsimfreq: number;
  viewport: Viewport | null;
  backgroundcolor: Color | null;
  particles: Particle[];
  edges: Edge[];
  halfplanes: Halfplane[];
  forces: ForceSpec[];
  collision: Collision | null;
  collisiondetection: string;
  particlecolors: IndexedColor[];
  edgecolors: IndexedColor[];
  halfplanecolors: IndexedColor[];
  particlepaths: ParticlePath[];
  /** <scenetag tag=...> values */
  tags: string[];
}

export interface Viewport {
  cx: number;
  cy: number;
  size: number;
}

// ---- unions by "type"

export type ClientMessage =
  | LoadMessage
  | PlayMessage
  | PauseMessage
  | StepMessage
  | ResetMessage
  | SpeedMessage
  | RateMessage
  | CodeMessage
  | CheckDerivativesMessage
  | PaintMessage
;
export type ServerMessage =
  | LoadedMessage
  | ProblemsMessage
  | StateMessage
  | ErrorMessage
  | CodeLoadedMessage
  | CodeErrorMessage
  | OutputMessage
  | DerivativesMessage
  | FluidLoadedMessage
;
