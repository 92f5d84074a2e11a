// GENERATED from src/fosssim/server/protocol.py by scripts/gen_protocol.py. Do not edit:
// change the Python models and run `python scripts/gen_protocol.py`.
/* eslint-disable */

// ---- binary frame layout and limits

export const STUDY_LEVELS_MAX = 8;
export const STUDY_INTEGRATORS_MAX = 5;
export const FRAME_KIND_VARIANT = 3;
export const VARIANT_PREFIX_BYTES = 8;
export const COMPARE_MIN = 2;
export const COMPARE_MAX = 4;
export const COMPARE_DT_RATIO_MAX = 1000.0;
export const WS_PATH = "/ws";
export const FRAME_KIND_POSITIONS = 1;
export const FRAME_KIND_POSITIONS_Q16 = 5;
export const Q16_MIN_PARTICLES = 32768;
export const Q16_BOX_BYTES = 32;
export const FRAME_KIND_FLUID = 2;
export const FRAME_KIND_RIGID = 4;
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

/**
 * Check ``source`` against an exercise's reference on every one of its scenes.
 *
 * Run in the sandbox, off the session's stepping; answered by ``exercise_checked``.
 */
export interface CheckExerciseMessage {
  type: "check_exercise";
  /** echoed in the answer */
  id: number;
  /** the exercise's name, as `GET /api/exercises` gives it */
  exercise: string;
  source: string;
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

/** Back to the single run, where it was (answered by ``compare_ended`` and ``state``). */
export interface CompareEndMessage {
  type: "compare_end";
}

/** No comparison runs (any more): the single run is the session's again. */
export interface CompareEndedMessage {
  type: "compare_ended";
  /** why: asked for, the scene changed, or what made it impossible to start */
  reason: string;
}

/** A comparison started: frame 0 of every variant follows, then ``state``. */
export interface CompareLoadedMessage {
  type: "compare_loaded";
  variants: VariantInfo[];
  /** number of particles (the same in every variant) */
  n: number;
  /** strain values per frame (the same in every variant) */
  triangles: number;
  /** the largest dt: what the comparison's steps count */
  dt: number;
  /** steps of that dt in the scene's duration */
  num_steps: number;
}

/**
 * Run the session's scene as 2 to 4 variants at once, from t = 0, paused.
 *
 * Answered by ``compare_loaded`` and frame 0 of every variant (kind FRAME_KIND_VARIANT),
 * or by ``compare_ended`` saying why not. Until ``compare_end`` (or a ``load`` or ``code``),
 * play, pause, step, reset, speed and rate act on all variants in lock-step: the step count
 * and ``state.step`` are steps of the largest dt, and each frame brings every variant that
 * still runs to the same time. The single run waits where it was.
 */
export interface CompareMessage {
  type: "compare";
  variants: Variant[];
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

/** The answer to ``check_exercise``: the report, or why there is none. */
export interface ExerciseCheckedMessage {
  type: "exercise_checked";
  /** the `check_exercise` message this answers */
  id: number;
  report: ExerciseReport | null;
  /** when `report` is null: why the check could not run */
  message: string;
}

/** An exercise checked (``fosssim.exercises.CheckReport``). */
export interface ExerciseReport {
  exercise: string;
  passed: boolean;
  scenes: SceneCheckResult[];
}

/** ``GET /api/exercises/{name}``. */
export interface ExerciseResponse {
  name: string;
  title: string;
  theme: string;
  order: number;
  /** Markdown with $..$ and $$..$$ maths */
  instructions: string;
  /** the module the editor starts the exercise with */
  stub: string;
  scenes: ExerciseScene[];
  /** a reference trajectory can be drawn as a ghost */
  has_reference: boolean;
}

/** One scene of an exercise, read as the page loads scenes. */
export interface ExerciseScene {
  /** the scene file's name, e.g. 'two_springs.xml' */
  name: string;
  /** null when the built-ins cannot read it */
  scene: Scene | null;
  /** why `scene` is null */
  problems: Problem[];
}

/** One exercise of ``GET /api/exercises``. */
export interface ExerciseSummary {
  /** what the routes and `check_exercise` call it */
  name: string;
  title: string;
  theme: string;
  /** its place in the course (the list is sorted by theme, then order) */
  order: number;
}

/** ``GET /api/exercises``: the shipped exercises and those of ``--exercises`` folders. */
export interface ExercisesResponse {
  exercises: ExerciseSummary[];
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

/** ``GET /api/exercises/{name}/reference/{scene}``: the right answer's trajectory. */
export interface ReferenceResponse {
  exercise: string;
  scene: string;
  /** particles */
  n: number;
  /** S: the trajectory has S + 1 states, step 0 first */
  steps: number;
  /** (S + 1) x N x 2, step-major, scene units */
  positions: number[];
}

/** Back to frame 0 of the current scene, paused. */
export interface ResetMessage {
  type: "reset";
}

/** One body of a rigid-body scene, as its frames move it. */
export interface RigidBodyGeometry {
  /** in body space: offsets (m) from the centre of mass at theta = 0, clockwise */
  vertices: [number, number][];
  /** M, kg */
  mass: number;
  /** I about the centre of mass, kg·m² */
  inertia: number;
  /** collision radius, m */
  r: number;
  fixed: boolean;
}

/** A rigid-body scene was loaded: frame 0 (kind FRAME_KIND_RIGID) follows. */
export interface RigidLoadedMessage {
  type: "rigid_loaded";
  scene: RigidScene;
  /** number of bodies; frames carry 6 float32 per body */
  n: number;
  dt: number;
  /** steps of the scene's duration */
  num_steps: number;
  bodies: RigidBodyGeometry[];
}

/** ``POST /api/rigid/parse`` (a ``ParseRequest``): the file read as a rigid-body scene. */
export interface RigidParseResponse {
  scene: RigidScene;
}

/** ``GET /api/rigid/scenes/{name}``: a rigid-body demo or workspace file. */
export interface RigidSceneResponse {
  name: string;
  scene: RigidScene;
  /** of a workspace file: what it held when read (a hash of its bytes), to send back as a save's base_version */
  version: string | null;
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

/** How one scene of an exercise went (``fosssim.exercises.SceneCheck``). */
export interface SceneCheckResult {
  scene: string;
  passed: boolean;
  steps: number;
  max_position_residual: number | null;
  max_velocity_residual: number | null;
  accumulated_position_residual: number | null;
  accumulated_velocity_residual: number | null;
  first_failing_step: number | null;
  /** what differs, in words (which particle, which impulse) */
  detail: string;
  /** the user's code failed or hit a limit: the message, with its line */
  error: string | null;
  /** 1-based line of `error` in the user's module, when it names one */
  error_line: number | null;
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
  /** what the scene should show (its <description>) */
  description: string;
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

/** Stop the study ``id`` now (its process is ended); answered by its ``study_result``. */
export interface StudyCancelMessage {
  type: "study_cancel";
  id: number;
}

export interface StudyConvergence {
  integrator: string;
  /** coarsest dt first */
  points: StudyPoint[];
  /** measured order; null with fewer than two points */
  order: number | null;
  /** indices of the points the order was fitted over */
  fitted: number[];
}

export interface StudyPoint {
  dt: number;
  steps: number;
  /** max position error at the end time; null where the run blew up or failed */
  error: number | null;
  failure: string;
}

export interface StudyProgressMessage {
  type: "study_progress";
  id: number;
  /** fraction of the study's work done */
  done: number;
  /** what runs now, e.g. 'explicit-euler: dt = 0.005, 4000 steps' */
  stage: string;
}

/**
 * Study the session's current scene: a dt sweep (measured order) and/or the largest
 * stable dt, for each integrator named (built-in ones; the scene is read with the
 * built-in forces). Runs in a process of the server's own; answered by
 * ``study_progress`` messages, then one ``study_result``. A new request cancels the
 * running one (its ``study_result`` says ``cancelled``).
 */
export interface StudyRequestMessage {
  type: "study_request";
  /** echoed in study_progress and study_result */
  id: number;
  integrators: string[];
  /** time steps of the sweep: dt, dt/2, ... dt/2^(levels-1) */
  levels: number;
  /** where errors are measured, s (null: the scene's duration) */
  end_time: number | null;
  convergence: boolean;
  stability: boolean;
}

/** The end of study ``id``: its results, or why there are none. */
export interface StudyResultMessage {
  type: "study_result";
  id: number;
  status: "done" | "cancelled" | "failed";
  /** why it failed, or what was cancelled */
  message: string;
  end_time: number | null;
  /** how errors are measured */
  norm: string;
  /** what errors are measured against */
  reference: string;
  /** how the order is fitted */
  fit_rule: string;
  /** the blow-up criterion of the stability search */
  criterion: string;
  convergence: StudyConvergence[];
  stability: StudyStability[];
}

export interface StudyStability {
  integrator: string;
  /** null: unstable already at the smallest dt tried */
  largest_stable_dt: number | null;
  /** null: stable at every dt tried */
  smallest_unstable_dt: number | null;
  summary: string;
}

/** One frame of the user's code in a traceback (frames of fosssim itself are cut). */
export interface TracebackEntry {
  line: number;
  function: string;
  /** the source line */
  text: string;
}

/** One run of a comparison: the session's scene with another integrator and/or dt. */
export interface Variant {
  /** an integrator's name (null: the scene's) */
  integrator: string | null;
  /** the time step in seconds (null: the scene's) */
  dt: number | null;
}

/** One variant stopped (blew up, or the user's code failed); the others go on. */
export interface VariantFailedMessage {
  type: "variant_failed";
  variant: number;
  /** why, for the legend */
  message: string;
  /** the variant's own step where it failed (its frames stop before it) */
  step: number;
  /** for a failure of the user's code */
  problem: CodeProblem | null;
}

/** One run of a comparison, as it runs. */
export interface VariantInfo {
  /** the variant's number in its frames' prefix */
  index: number;
  /** e.g. "symplectic-euler, dt=0.01" */
  label: string;
  integrator: string;
  dt: number;
  /** its own steps of the scene's duration */
  num_steps: number;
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

/**
 * A body: the indices of its vertices (>= 2, clockwise), velocity of its centre of mass
 * (m/s), angular velocity (rad/s), collision radius ``r`` (m, > 0) and whether it is fixed
 * (never integrated; it keeps its file velocity).
 */
export interface RigidBody {
  vertices: number[];
  vx: number;
  vy: number;
  omega: number;
  r: number;
  fixed: boolean;
}

/** Contact handling: detection (only "all-pairs") and the response to the contacts. */
export interface RigidCollision {
  detection: string;
  response: string;
}

/** A uniform acceleration (m/s²): force M·g on every body. */
export interface RigidGravity {
  fx: number;
  fy: number;
}

/** A rigid-body scene with every default filled in. */
export interface RigidScene {
  simtype: "rigid-body";
  description: string;
  duration: number;
  /** <rigidbodyintegrator type=...> */
  integrator: string;
  /** <rigidbodyintegrator dt=...> (s) */
  dt: number;
  maxsimfreq: number;
  viewport: Viewport | null;
  vertices: RigidVertex[];
  bodies: RigidBody[];
  gravity: RigidGravity[];
  springs: RigidSpring[];
  winds: RigidWind[];
  collision: RigidCollision | null;
}

/**
 * A zero-mass spring between two points. ``i`` / ``j``: a body index, or -1 for a point
 * fixed in the world at (pix, piy) / (pjx, pjy); for a body, the point is a body-space
 * offset from its centre of mass at theta = 0. ``k`` in N/m, ``l0`` rest length in m.
 */
export interface RigidSpring {
  i: number;
  pix: number;
  piy: number;
  j: number;
  pjx: number;
  pjy: number;
  k: number;
  l0: number;
}

/** One mass point of the pool: position (m) at t = 0 and mass (kg, > 0). */
export interface RigidVertex {
  x: number;
  y: number;
  m: number;
}

/**
 * Wind of velocity (fx, fy) (m/s) pushing on every edge in proportion ``beta`` (kg/(m·s))
 * to the normal relative speed, sampled at ``pointsperedge`` points per edge.
 */
export interface RigidWind {
  beta: number;
  fx: number;
  fy: number;
  pointsperedge: number;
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
  | StudyRequestMessage
  | StudyCancelMessage
  | CompareMessage
  | CompareEndMessage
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
  | CheckExerciseMessage
;
export type ServerMessage =
  | StudyProgressMessage
  | StudyResultMessage
  | CompareLoadedMessage
  | VariantFailedMessage
  | CompareEndedMessage
  | LoadedMessage
  | ProblemsMessage
  | StateMessage
  | ErrorMessage
  | CodeLoadedMessage
  | CodeErrorMessage
  | OutputMessage
  | DerivativesMessage
  | FluidLoadedMessage
  | ExerciseCheckedMessage
  | RigidLoadedMessage
;
