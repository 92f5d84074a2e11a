"""The web app's message schema, in one place: HTTP bodies, WebSocket messages, frame layout.

Everything the page and the server say to each other is declared here, as
pydantic models (JSON) and constants (the binary frame). ``web/src/protocol.ts``
is generated from this module (``python scripts/gen_protocol.py``) and a test
fails when the checked-in file differs, so both sides always agree.

A field with a default is always present in what the server sends, and the
generated TypeScript types make it required; the server accepts messages with
it left out.
"""

from __future__ import annotations

import struct
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field

from fosssim.scene import Problem as CoreProblem
from fosssim.kinds.fluids.scene import FluidScene
from fosssim.kinds.rigid.frames import FRAME_KIND_RIGID
from fosssim.kinds.rigid.scene import RigidScene
from fosssim.scene import Scene

__all__ = [
    "WS_PATH", "FRAME_KIND_POSITIONS", "FRAME_KIND_POSITIONS_Q16", "Q16_MIN_PARTICLES",
    "Q16_BOX_BYTES", "FRAME_KIND_FLUID", "FLUID_LAYERS", "FRAME_KIND_RIGID",
    "RigidBodyGeometry", "RigidLoadedMessage", "RigidSceneResponse", "RigidParseResponse",
    "FRAME_HEADER_FORMAT", "FRAME_HEADER_BYTES",
    "FRAME_OFFSETS", "STEPS_PER_FRAME_MAX", "RATE_MIN", "RATE_MAX", "RATE_DEFAULT",
    "STEP_COUNT_MAX", "MESH_SHAPES", "MESH_SIDES", "CODE_MAX_CHARS", "CODE_SUFFIX",
    "LIMIT_KINDS",
    "Problem", "ParamInfo", "ForceType", "SandboxInfo", "InfoResponse", "CodeFilesResponse",
    "CodeFile", "OpenRequest", "CodeMessage", "CheckDerivativesMessage", "TracebackEntry", "CodeProblem",
    "CodeLoadedMessage", "CodeErrorMessage", "OutputMessage", "DerivativeProblem",
    "DerivativesMessage", "SceneSummary", "ScenesResponse",
    "SceneResponse", "ProblemsResponse", "SaveRequest", "SaveResponse", "ParseRequest",
    "ParseResponse", "ExportRequest", "MeshRequest", "MeshResponse",
    "LoadMessage", "PlayMessage", "PauseMessage", "StepMessage", "ResetMessage",
    "SpeedMessage", "RateMessage", "ClientMessage",
    "LoadedMessage", "ProblemsMessage", "StateMessage", "ErrorMessage", "ServerMessage",
    "ExerciseSummary", "ExercisesResponse", "ExerciseScene", "ExerciseResponse",
    "ReferenceResponse", "CheckExerciseMessage", "SceneCheckResult", "ExerciseReport",
    "ExerciseCheckedMessage",
    "SCHEMA_MODELS", "SCHEMA_UNIONS", "SCHEMA_CONSTANTS",
    "StudyRequestMessage", "StudyCancelMessage", "StudyProgressMessage", "StudyPoint",
    "StudyConvergence", "StudyStability", "StudyResultMessage", "STUDY_LEVELS_MAX",
    "STUDY_INTEGRATORS_MAX",
    "pack_frame_header", "positions_frame_bytes",
    "FRAME_KIND_VARIANT", "VARIANT_PREFIX_FORMAT", "VARIANT_PREFIX_BYTES", "COMPARE_MIN",
    "COMPARE_MAX", "COMPARE_DT_RATIO_MAX", "Variant", "CompareMessage", "CompareEndMessage",
    "VariantInfo", "CompareLoadedMessage", "VariantFailedMessage", "CompareEndedMessage",
    "pack_variant_prefix",
]

# ---------------------------------------------------------------------------
# constants

WS_PATH = "/ws"

# Binary frame, little-endian: uint32 kind, uint32 step, float64 t, float64 kinetic,
# float64 potential, float64 momentum_x, float64 momentum_y, then float32 xy[2N].
# Readers take N from the `loaded` message and ignore any trailing bytes (a later
# version may append velocities and impulses).
# A scene with constant strain triangles (``loaded.triangles``, T of them) appends
# float32 strain[T] right after the positions, at byte 48 + 8N: each triangle's
# principal strain (``fosssim.forces.elastic_cst.triangle_strain``).
FRAME_KIND_POSITIONS = 1
# Scenes of Q16_MIN_PARTICLES particles or more send their positions as 16-bit fractions of
# the frame's bounding box instead (half the bytes: a browser receives a WebSocket message of
# 0.8 MB, a 100,000-particle frame, at a fraction of the rate of one of 0.4 MB): the same
# 48-byte header with kind FRAME_KIND_POSITIONS_Q16, then float64 x0, y0, sx, sy
# (Q16_BOX_BYTES), then uint16 q[2N], the position of particle i being
# (x0 + q[2i] sx, y0 + q[2i+1] sy): within half a step (s = extent / 65535) of the float64
# state, 1/130,000 of the box. Strain (float32 T) follows at byte 48 + 32 + 4N.
FRAME_KIND_POSITIONS_Q16 = 5
Q16_MIN_PARTICLES = 32_768
Q16_BOX_FORMAT = "<dddd"
Q16_BOX_BYTES = 32
FRAME_KIND_FLUID = 2   # stable fluids: the header, then float32 layers (kinds/fluids/frames.py)
# FRAME_KIND_RIGID (4, imported above): rigid bodies: the header, float64 energies and angular
# momentum, float32 per body (X, theta, V, omega), then the contacts (kinds/rigid/frames.py)
FLUID_LAYERS = ("dye", "u", "v", "pressure")
FRAME_HEADER_FORMAT = "<IIddddd"
FRAME_HEADER_BYTES = struct.calcsize(FRAME_HEADER_FORMAT)
FRAME_OFFSETS = {
    "kind": 0, "step": 4, "t": 8, "kinetic": 16, "potential": 24,
    "momentum_x": 32, "momentum_y": 40, "positions": 48,
}
assert FRAME_HEADER_BYTES == 48 == FRAME_OFFSETS["positions"]
assert struct.calcsize(Q16_BOX_FORMAT) == Q16_BOX_BYTES

# Compare runs: a frame of variant k is an 8-byte prefix, uint32 FRAME_KIND_VARIANT and
# uint32 k, then the whole frame of that run as above (its own 48-byte header, positions,
# strain). The single run's frames are unchanged.
FRAME_KIND_VARIANT = 3
VARIANT_PREFIX_FORMAT = "<II"
VARIANT_PREFIX_BYTES = struct.calcsize(VARIANT_PREFIX_FORMAT)
assert VARIANT_PREFIX_BYTES == 8
COMPARE_MIN = 2            # variants of one comparison
COMPARE_MAX = 4
COMPARE_DT_RATIO_MAX = 1000.0  # largest dt / smallest dt: every variant steps each frame

STEPS_PER_FRAME_MAX = 1000
STEP_COUNT_MAX = 100_000
RATE_MIN = 0.1      # frames per second while playing
RATE_MAX = 240.0
RATE_DEFAULT = 60.0

CODE_MAX_CHARS = 200_000   # a user's module, in characters
CODE_SUFFIX = ".py"
LIMIT_KINDS = ("time", "memory", "processes", "file size", "files", "network", "crash")

MESH_SHAPES = ("rectangle", "disc", "polygon", "rod")
MESH_SIDES = ("left", "right", "top", "bottom")


def pack_frame_header(step: int, t: float, kinetic: float, potential: float,
                      momentum_x: float, momentum_y: float,
                      kind: int = FRAME_KIND_POSITIONS) -> bytes:
    """The 48-byte header of a positions frame (``kind``: FRAME_KIND_POSITIONS or _Q16)."""
    return struct.pack(FRAME_HEADER_FORMAT, kind, step, t, kinetic, potential,
                       momentum_x, momentum_y)


def positions_frame_bytes(n: int, triangles: int = 0) -> int:
    """Bytes of a positions frame of ``n`` particles and ``triangles`` strain values, as
    the steppers write it: float32 positions, or 16-bit ones from Q16_MIN_PARTICLES on."""
    positions = Q16_BOX_BYTES + 4 * n if n >= Q16_MIN_PARTICLES else 8 * n
    return FRAME_HEADER_BYTES + positions + 4 * triangles


def pack_variant_prefix(variant: int) -> bytes:
    """The 8 bytes put before a run's frame to say which variant of a comparison it is."""
    return struct.pack(VARIANT_PREFIX_FORMAT, FRAME_KIND_VARIANT, variant)


class _Message(BaseModel):
    model_config = ConfigDict(extra="forbid")


# ---------------------------------------------------------------------------
# shared parts


class Problem(_Message):
    """One thing wrong with a scene (``fosssim.scene.Problem``, without the file name)."""

    kind: str
    index: int | None = None
    attribute: str | None = None
    message: str
    line: int | None = None

    @classmethod
    def of(cls, p: CoreProblem) -> Problem:
        return cls(kind=p.kind, index=p.index, attribute=p.attribute, message=p.message,
                   line=p.line)


# ---------------------------------------------------------------------------
# HTTP

_USER_FORCES = ("force types of the user's code (as in `code_loaded`), accepted as known "
                "types: their declared parameters are checked, their own rules in the worker")


class ParamInfo(_Message):
    """One parameter of a force type (``fosssim.Param.describe()``)."""

    name: str
    kind: Literal["float", "int", "particle", "edge", "bool"]
    required: bool
    default: float | int | None = None
    rule: Literal["any", "positive", "nonnegative", "below_one"]
    doc: str = ""


class ForceType(_Message):
    """A force the scene builder can add (``fosssim.Force.describe()``)."""

    type: str
    description: str
    params: list[ParamInfo]
    has_energy: bool
    has_hess_x: bool
    has_hess_v: bool


class SandboxInfo(_Message):
    """How users' code is run (``fosssim.sandbox.describe()``), as ``fosssim serve`` reports it."""

    enabled: bool = Field(description="users' code runs in sandboxed worker processes")
    layers: list[str] = Field(description="the protections in force, one line each")
    missing: list[str] = Field(description="protections this machine cannot give, with what "
                               "is used instead")


class InfoResponse(_Message):
    """``GET /api/info``."""

    version: str
    workspace: str | None
    forces: list[ForceType]
    integrators: list[str]
    collision_types: list[str]
    code_stub: str = Field("", description="the module the code editor starts with")
    sandbox: SandboxInfo



class SceneSummary(_Message):
    name: str
    title: str
    source: Literal["demo", "workspace"]
    description: str = Field("", description="what the scene should show (its <description>)")


class ScenesResponse(_Message):
    """``GET /api/scenes``: the demos, then the workspace's .xml/.json files."""

    scenes: list[SceneSummary]


class SceneResponse(_Message):
    """``GET /api/scenes/{name}``."""

    name: str
    scene: Scene
    version: str | None = Field(None, description="of a workspace file: what it held when read "
                                "(a hash of its bytes), to send back as a save's base_version")


class ProblemsResponse(_Message):
    """Any 4xx answer about a scene: what is wrong and where."""

    problems: list[Problem]


class OpenRequest(_Message):
    """``POST /api/open``: a workspace scene read with the user's force types known.

    (``GET /api/scenes/{name}`` reads with the built-ins only.) Answered as that GET.
    """

    name: str
    forces: list[ForceType] = Field(default_factory=list, description=_USER_FORCES)


class SaveRequest(_Message):
    """``PUT /api/scenes/{name}``."""

    scene: dict[str, Any] = Field(description="SceneJSON; validated by the server", json_schema_extra={"tsType": "Scene"})
    format: Literal["xml", "json"] = "json"
    overwrite: bool = Field(False, description="replace a file of that name; without it an "
                            "existing file is kept and the answer is 412")
    forces: list[ForceType] = Field(default_factory=list, description=_USER_FORCES)
    base_version: str | None = Field(None, description="the version of the file the scene was "
                                     "opened from: if the file has changed since, it is kept "
                                     "and the answer is 409")


class SaveResponse(_Message):
    name: str
    version: str | None = Field(None, description="the saved file's version")


class ParseRequest(_Message):
    """``POST /api/parse``: a file the user picked or dropped."""

    text: str
    format: Literal["xml", "json"]
    filename: str = ""
    forces: list[ForceType] = Field(default_factory=list, description=_USER_FORCES)


class ParseResponse(_Message):
    scene: Scene


class ExportRequest(_Message):
    """``POST /api/export``: answered with the file's text."""

    scene: dict[str, Any] = Field(description="SceneJSON; validated by the server", json_schema_extra={"tsType": "Scene"})
    format: Literal["xml", "json"]
    forces: list[ForceType] = Field(default_factory=list, description=_USER_FORCES)


class CodeFilesResponse(_Message):
    """``GET /api/code``: the workspace's .py files."""

    files: list[str]


class CodeFile(_Message):
    """``GET /api/code/{name}``, and the body of ``PUT /api/code/{name}``."""

    name: str = ""
    source: str = Field(max_length=CODE_MAX_CHARS)
    overwrite: bool = Field(True, description="PUT: replace a file of that name (else 412)")


class MeshRequest(_Message):
    """``POST /api/mesh``: an elastic body made by ``fosssim.mesh``.

    Only the fields of ``shape`` are used: rectangle (width, height, nx, ny),
    disc (radius, rings), polygon (points, spacing), rod (points, segments,
    stretch, bend). Sheets use youngsmodulus, poissonratio and density (mass per
    area); rods use density as mass per length. The body is moved by (cx, cy);
    ``fixed`` names sides of its bounding box whose particles are held still.
    """

    shape: Literal["rectangle", "disc", "polygon", "rod"]
    width: float = 2.0
    height: float = 1.0
    nx: int = 16
    ny: int = 8
    radius: float = 1.0
    rings: int = 6
    points: list[tuple[float, float]] = Field(default_factory=list)
    spacing: float = 0.2
    segments: int | None = None
    youngsmodulus: float = 1000.0
    poissonratio: float = 0.3
    density: float = 1.0
    stretch: float = 100.0
    bend: float = 1.0
    cx: float = 0.0
    cy: float = 0.0
    fixed: list[Literal["left", "right", "top", "bottom"]] = Field(default_factory=list)


class MeshResponse(_Message):
    """The body as a scene (no gravity, implicit Euler): the page appends its parts."""

    scene: Scene


class ExerciseSummary(_Message):
    """One exercise of ``GET /api/exercises``."""

    name: str = Field(description="what the routes and `check_exercise` call it")
    title: str
    theme: str
    order: int = Field(description="its place in the course (the list is sorted by theme, then order)")


class ExercisesResponse(_Message):
    """``GET /api/exercises``: the shipped exercises and those of ``--exercises`` folders."""

    exercises: list[ExerciseSummary]


class ExerciseScene(_Message):
    """One scene of an exercise, read as the page loads scenes."""

    name: str = Field(description="the scene file's name, e.g. 'two_springs.xml'")
    scene: Scene | None = Field(None, description="null when the built-ins cannot read it")
    problems: list[Problem] = Field(default_factory=list,
                                    description="why `scene` is null")


class ExerciseResponse(_Message):
    """``GET /api/exercises/{name}``."""

    name: str
    title: str
    theme: str
    order: int
    instructions: str = Field(description="Markdown with $..$ and $$..$$ maths")
    stub: str = Field(description="the module the editor starts the exercise with")
    scenes: list[ExerciseScene]
    has_reference: bool = Field(description="a reference trajectory can be drawn as a ghost")


class ReferenceResponse(_Message):
    """``GET /api/exercises/{name}/reference/{scene}``: the right answer's trajectory."""

    exercise: str
    scene: str
    n: int = Field(description="particles")
    steps: int = Field(description="S: the trajectory has S + 1 states, step 0 first")
    positions: list[float] = Field(description="(S + 1) x N x 2, step-major, scene units")


class SceneCheckResult(_Message):
    """How one scene of an exercise went (``fosssim.exercises.SceneCheck``)."""

    scene: str
    passed: bool
    steps: int
    max_position_residual: float | None = None
    max_velocity_residual: float | None = None
    accumulated_position_residual: float | None = None
    accumulated_velocity_residual: float | None = None
    first_failing_step: int | None = None
    detail: str = Field("", description="what differs, in words (which particle, which impulse)")
    error: str | None = Field(None, description="the user's code failed or hit a limit: the "
                              "message, with its line")
    error_line: int | None = Field(None, description="1-based line of `error` in the user's "
                                   "module, when it names one")


class ExerciseReport(_Message):
    """An exercise checked (``fosssim.exercises.CheckReport``)."""

    exercise: str
    passed: bool
    scenes: list[SceneCheckResult]


# ---------------------------------------------------------------------------
# WebSocket, page -> server (JSON text)


class LoadMessage(_Message):
    """Replace the session's scene (paused at frame 0), or get ``problems`` and keep the old one."""

    type: Literal["load"]
    scene: dict[str, Any] = Field(description="SceneJSON; validated by the server", json_schema_extra={"tsType": "Scene"})


class PlayMessage(_Message):
    type: Literal["play"]


class PauseMessage(_Message):
    type: Literal["pause"]


class StepMessage(_Message):
    """Take ``count`` steps (while paused), sending one frame per step."""

    type: Literal["step"]
    count: int = Field(1, ge=1, le=STEP_COUNT_MAX)


class ResetMessage(_Message):
    """Back to frame 0 of the current scene, paused."""

    type: Literal["reset"]


class SpeedMessage(_Message):
    """Simulation steps taken per frame sent while playing."""

    type: Literal["speed"]
    steps_per_frame: int = Field(ge=1, le=STEPS_PER_FRAME_MAX)


class RateMessage(_Message):
    """Frames sent per second while playing."""

    type: Literal["rate"]
    fps: float = Field(ge=RATE_MIN, le=RATE_MAX)


class CodeMessage(_Message):
    """Run the user's module in this session's sandbox, in place of the last one.

    Its forces and integrators join the built-ins (and replace those of the same name);
    the session's scene is loaded again with them and starts from frame 0, playing if it
    was. An empty ``source`` goes back to the built-ins. Answered by ``code_loaded``, or
    by ``code_error`` with the previous code and scene left running.
    """

    type: Literal["code"]
    source: str = Field(max_length=CODE_MAX_CHARS)
    filename: str = Field("user.py", description="the name tracebacks give the module")
    id: int = Field(0, description="echoed in the answer (code_loaded or code_error)")


class CheckDerivativesMessage(_Message):
    """Finite-difference checks of every force's gradient and Hessians at the current state."""

    type: Literal["check_derivatives"]
    id: int = Field(0, description="echoed in the answer (derivatives or code_error)")


class CheckExerciseMessage(_Message):
    """Check ``source`` against an exercise's reference on every one of its scenes.

    Run in the sandbox, off the session's stepping; answered by ``exercise_checked``.
    """

    type: Literal["check_exercise"]
    id: int = Field(0, description="echoed in the answer")
    exercise: str = Field(description="the exercise's name, as `GET /api/exercises` gives it")
    source: str = Field(max_length=CODE_MAX_CHARS)


class PaintMessage(_Message):
    """Stable fluids: add dye and push the fluid in a disc (fractions of the box, y down).

    The amounts fall off linearly to the disc's edge; while paused, a frame answers.
    """

    type: Literal["paint"]
    x: float = Field(ge=0, le=1)
    y: float = Field(ge=0, le=1)
    radius: float = Field(0.05, gt=0, le=1)
    dye: float = Field(0.0, ge=-100, le=100, description="density added at the centre")
    du: float = Field(0.0, ge=-1000, le=1000, description="velocity added, rightwards")
    dv: float = Field(0.0, ge=-1000, le=1000, description="velocity added, downwards")


class Variant(_Message):
    """One run of a comparison: the session's scene with another integrator and/or dt."""

    integrator: str | None = Field(None, description="an integrator's name (null: the scene's)")
    dt: float | None = Field(None, gt=0, description="the time step in seconds (null: the "
                             "scene's)")


class CompareMessage(_Message):
    """Run the session's scene as 2 to 4 variants at once, from t = 0, paused.

    Answered by ``compare_loaded`` and frame 0 of every variant (kind FRAME_KIND_VARIANT),
    or by ``compare_ended`` saying why not. Until ``compare_end`` (or a ``load`` or ``code``),
    play, pause, step, reset, speed and rate act on all variants in lock-step: the step count
    and ``state.step`` are steps of the largest dt, and each frame brings every variant that
    still runs to the same time. The single run waits where it was.
    """

    type: Literal["compare"]
    variants: list[Variant] = Field(min_length=COMPARE_MIN, max_length=COMPARE_MAX)


class CompareEndMessage(_Message):
    """Back to the single run, where it was (answered by ``compare_ended`` and ``state``)."""

    type: Literal["compare_end"]


# --- studies (fosssim.study, run by server/studying.py) ------------------------------

STUDY_LEVELS_MAX = 8
STUDY_INTEGRATORS_MAX = 5


class StudyRequestMessage(_Message):
    """Study the session's current scene: a dt sweep (measured order) and/or the largest
    stable dt, for each integrator named (built-in ones; the scene is read with the
    built-in forces). Runs in a process of the server's own; answered by
    ``study_progress`` messages, then one ``study_result``. A new request cancels the
    running one (its ``study_result`` says ``cancelled``)."""

    type: Literal["study_request"]
    id: int = Field(0, description="echoed in study_progress and study_result")
    integrators: list[str] = Field(min_length=1, max_length=STUDY_INTEGRATORS_MAX)
    levels: int = Field(5, ge=2, le=STUDY_LEVELS_MAX,
                        description="time steps of the sweep: dt, dt/2, ... dt/2^(levels-1)")
    end_time: float | None = Field(None, gt=0, description="where errors are measured, s "
                                   "(null: the scene's duration)")
    convergence: bool = True
    stability: bool = False


class StudyCancelMessage(_Message):
    """Stop the study ``id`` now (its process is ended); answered by its ``study_result``."""

    type: Literal["study_cancel"]
    id: int = 0


class StudyProgressMessage(_Message):
    type: Literal["study_progress"] = "study_progress"
    id: int
    done: float = Field(ge=0, le=1, description="fraction of the study's work done")
    stage: str = Field(description="what runs now, e.g. 'explicit-euler: dt = 0.005, 4000 steps'")


class StudyPoint(_Message):
    dt: float
    steps: int
    error: float | None = Field(description="max position error at the end time; null where "
                                "the run blew up or failed")
    failure: str = ""


class StudyConvergence(_Message):
    integrator: str
    points: list[StudyPoint] = Field(description="coarsest dt first")
    order: float | None = Field(description="measured order; null with fewer than two points")
    fitted: list[int] = Field(description="indices of the points the order was fitted over")


class StudyStability(_Message):
    integrator: str
    largest_stable_dt: float | None = Field(description="null: unstable already at the "
                                            "smallest dt tried")
    smallest_unstable_dt: float | None = Field(description="null: stable at every dt tried")
    summary: str


class StudyResultMessage(_Message):
    """The end of study ``id``: its results, or why there are none."""

    type: Literal["study_result"] = "study_result"
    id: int
    status: Literal["done", "cancelled", "failed"]
    message: str = Field("", description="why it failed, or what was cancelled")
    end_time: float | None = None
    norm: str = Field("", description="how errors are measured")
    reference: str = Field("", description="what errors are measured against")
    fit_rule: str = Field("", description="how the order is fitted")
    criterion: str = Field("", description="the blow-up criterion of the stability search")
    convergence: list[StudyConvergence] = Field(default_factory=list)
    stability: list[StudyStability] = Field(default_factory=list)


ClientMessage = Annotated[
    Union[StudyRequestMessage, StudyCancelMessage, CompareMessage, CompareEndMessage,
          LoadMessage, PlayMessage, PauseMessage, StepMessage, ResetMessage, SpeedMessage,
          RateMessage, CodeMessage, CheckDerivativesMessage, PaintMessage, CheckExerciseMessage],
    Field(discriminator="type"),
]


# ---------------------------------------------------------------------------
# WebSocket, server -> page (JSON text; frames are binary, see FRAME_*)


class LoadedMessage(_Message):
    """A scene was loaded: frame 0 follows as a binary frame."""

    type: Literal["loaded"] = "loaded"
    scene: Scene
    n: int = Field(description="number of particles")
    dt: float
    num_steps: int = Field(description="steps of the scene's duration")
    edges: list[tuple[int, int]]
    triangles: list[tuple[int, int, int]] = Field(
        default_factory=list,
        description="particles of each constant strain triangle, in the order of the "
                    "strain values appended to every frame")


class RigidBodyGeometry(_Message):
    """One body of a rigid-body scene, as its frames move it."""

    vertices: list[tuple[float, float]] = Field(description="in body space: offsets (m) from "
                                                "the centre of mass at theta = 0, clockwise")
    mass: float = Field(description="M, kg")
    inertia: float = Field(description="I about the centre of mass, kg·m²")
    r: float = Field(description="collision radius, m")
    fixed: bool


class RigidLoadedMessage(_Message):
    """A rigid-body scene was loaded: frame 0 (kind FRAME_KIND_RIGID) follows."""

    type: Literal["rigid_loaded"] = "rigid_loaded"
    scene: RigidScene
    n: int = Field(description="number of bodies; frames carry 6 float32 per body")
    dt: float
    num_steps: int = Field(description="steps of the scene's duration")
    bodies: list[RigidBodyGeometry]


class RigidSceneResponse(_Message):
    """``GET /api/rigid/scenes/{name}``: a rigid-body demo or workspace file."""

    name: str
    scene: RigidScene
    version: str | None = Field(None, description="of a workspace file: what it held when read "
                                "(a hash of its bytes), to send back as a save's base_version")


class RigidParseResponse(_Message):
    """``POST /api/rigid/parse`` (a ``ParseRequest``): the file read as a rigid-body scene."""

    scene: RigidScene


class FluidLoadedMessage(_Message):
    """A stable-fluids scene was loaded: frame 0 (kind FRAME_KIND_FLUID) follows."""

    type: Literal["fluid_loaded"] = "fluid_loaded"
    scene: FluidScene
    n: int = Field(description="cells per side; frames carry N x N values per layer")
    dt: float
    num_steps: int = Field(description="steps of the scene's duration")


class ProblemsMessage(_Message):
    """A ``load`` was refused; the previous scene goes on as it was."""

    type: Literal["problems"] = "problems"
    problems: list[Problem]


class StateMessage(_Message):
    """Sent after play, pause, reset and when playing stops by itself."""

    type: Literal["state"] = "state"
    playing: bool
    step: int


class ErrorMessage(_Message):
    """Something failed (the simulation, or a message the server could not read)."""

    type: Literal["error"] = "error"
    message: str


class TracebackEntry(_Message):
    """One frame of the user's code in a traceback (frames of fosssim itself are cut)."""

    line: int
    function: str
    text: str = Field("", description="the source line")


class CodeProblem(_Message):
    """What went wrong in the user's code, or which limit it hit."""

    message: str = Field(description="e.g. \"ZeroDivisionError: division by zero\", or the limit's text")
    line: int | None = Field(None, description="1-based line in the user's module")
    column: int | None = Field(None, description="1-based column, for syntax errors")
    traceback: list[TracebackEntry] = Field(default_factory=list,
                                            description="innermost last")
    limit: Literal["time", "memory", "processes", "file size", "files", "network",
                   "crash"] | None = None
    during: str = Field("", description="what was running: 'loading the code', 'step 12', ...")


class CodeLoadedMessage(_Message):
    """The user's module ran; what it added (the builder offers its forces)."""

    type: Literal["code_loaded"] = "code_loaded"
    id: int = Field(0, description="the `code` message this answers")
    forces: list[ForceType] = Field(description="the force types the code defines")
    integrators: list[str] = Field(description="the integrator names the code defines")
    replaced: list[str] = Field(description="built-in names the code replaces")
    all_integrators: list[str] = Field(description="every integrator the session now knows")


class CodeErrorMessage(_Message):
    """The user's code failed or hit a limit; frames sent before it are kept."""

    type: Literal["code_error"] = "code_error"
    id: int | None = Field(None, description="the `code` or `check_derivatives` message this "
                           "answers; null for a failure while stepping or loading a scene")
    problem: CodeProblem


class OutputMessage(_Message):
    """What the user's code printed (stdout and stderr), in order."""

    type: Literal["output"] = "output"
    text: str


class DerivativeProblem(_Message):
    """One entry where a force's derivative disagrees with its finite difference."""

    force: str = Field(description="the force type (XML name)")
    instance: int = Field(description="the instance, counted within its type in file order")
    quantity: Literal["gradient", "hess_x", "hess_v"]
    row: int = Field(description="degree of freedom: particle row // 2, x if even, y if odd")
    col: int | None = Field(None, description="for Hessians, the column's degree of freedom")
    expected: float | None = Field(description="the finite difference (null: not finite)")
    got: float | None = Field(description="what the code computed (null: not finite)")
    error: float | None = Field(description="|got - expected| relative to the instance's own "
                                "scale; null where a value is not finite")


class DerivativesMessage(_Message):
    """The result of ``check_derivatives``."""

    type: Literal["derivatives"] = "derivatives"
    id: int = Field(0, description="the `check_derivatives` message this answers")
    ok: bool
    checked: list[str] = Field(description="one line per force type: what was checked")
    problems: list[DerivativeProblem] = Field(description="the worst entries first")


class ExerciseCheckedMessage(_Message):
    """The answer to ``check_exercise``: the report, or why there is none."""

    type: Literal["exercise_checked"] = "exercise_checked"
    id: int = Field(0, description="the `check_exercise` message this answers")
    report: ExerciseReport | None = None
    message: str = Field("", description="when `report` is null: why the check could not run")


class VariantInfo(_Message):
    """One run of a comparison, as it runs."""

    index: int = Field(description="the variant's number in its frames' prefix")
    label: str = Field(description='e.g. "symplectic-euler, dt=0.01"')
    integrator: str
    dt: float
    num_steps: int = Field(description="its own steps of the scene's duration")


class CompareLoadedMessage(_Message):
    """A comparison started: frame 0 of every variant follows, then ``state``."""

    type: Literal["compare_loaded"] = "compare_loaded"
    variants: list[VariantInfo]
    n: int = Field(description="number of particles (the same in every variant)")
    triangles: int = Field(description="strain values per frame (the same in every variant)")
    dt: float = Field(description="the largest dt: what the comparison's steps count")
    num_steps: int = Field(description="steps of that dt in the scene's duration")


class VariantFailedMessage(_Message):
    """One variant stopped (blew up, or the user's code failed); the others go on."""

    type: Literal["variant_failed"] = "variant_failed"
    variant: int
    message: str = Field(description="why, for the legend")
    step: int = Field(description="the variant's own step where it failed (its frames stop "
                      "before it)")
    problem: CodeProblem | None = Field(None, description="for a failure of the user's code")


class CompareEndedMessage(_Message):
    """No comparison runs (any more): the single run is the session's again."""

    type: Literal["compare_ended"] = "compare_ended"
    reason: str = Field(description="why: asked for, the scene changed, or what made it "
                        "impossible to start")


ServerMessage = Annotated[
    Union[StudyProgressMessage, StudyResultMessage, CompareLoadedMessage, VariantFailedMessage, CompareEndedMessage,
          LoadedMessage, ProblemsMessage, StateMessage, ErrorMessage, CodeLoadedMessage,
          CodeErrorMessage, OutputMessage, DerivativesMessage, FluidLoadedMessage,
          ExerciseCheckedMessage, RigidLoadedMessage],
    Field(discriminator="type"),
]

# What the TypeScript generator writes, in this order.
SCHEMA_MODELS: list[type[BaseModel]] = [
    StudyRequestMessage, StudyCancelMessage, StudyProgressMessage, StudyPoint,
    StudyConvergence, StudyStability, StudyResultMessage,
    Variant, CompareMessage, CompareEndMessage, VariantInfo, CompareLoadedMessage,
    VariantFailedMessage, CompareEndedMessage,
    Problem, ParamInfo, ForceType, SandboxInfo, InfoResponse, SceneSummary, ScenesResponse,
    SceneResponse, ProblemsResponse, OpenRequest, SaveRequest, SaveResponse, ParseRequest, ParseResponse,
    ExportRequest, CodeFilesResponse, CodeFile, MeshRequest, MeshResponse,
    LoadMessage, PlayMessage, PauseMessage, StepMessage, ResetMessage, SpeedMessage, RateMessage,
    CodeMessage, CheckDerivativesMessage, PaintMessage,
    LoadedMessage, FluidLoadedMessage, ProblemsMessage, StateMessage, ErrorMessage, TracebackEntry, CodeProblem,
    CodeLoadedMessage, CodeErrorMessage, OutputMessage, DerivativeProblem, DerivativesMessage,
    ExerciseSummary, ExercisesResponse, ExerciseScene, ExerciseResponse, ReferenceResponse,
    CheckExerciseMessage, SceneCheckResult, ExerciseReport, ExerciseCheckedMessage,
    RigidBodyGeometry, RigidLoadedMessage, RigidSceneResponse, RigidParseResponse,
]
SCHEMA_UNIONS: dict[str, list[type[BaseModel]]] = {
    "ClientMessage": [StudyRequestMessage, StudyCancelMessage, CompareMessage, CompareEndMessage,
                      LoadMessage, PlayMessage, PauseMessage, StepMessage, ResetMessage,
                      SpeedMessage, RateMessage, CodeMessage, CheckDerivativesMessage,
                      PaintMessage, CheckExerciseMessage],
    "ServerMessage": [StudyProgressMessage, StudyResultMessage, CompareLoadedMessage, VariantFailedMessage, CompareEndedMessage,
                      LoadedMessage, ProblemsMessage, StateMessage, ErrorMessage,
                      CodeLoadedMessage, CodeErrorMessage, OutputMessage, DerivativesMessage,
                      FluidLoadedMessage, ExerciseCheckedMessage, RigidLoadedMessage],
}
SCHEMA_CONSTANTS: dict[str, Any] = {
    "STUDY_LEVELS_MAX": STUDY_LEVELS_MAX,
    "STUDY_INTEGRATORS_MAX": STUDY_INTEGRATORS_MAX,
    "FRAME_KIND_VARIANT": FRAME_KIND_VARIANT,
    "VARIANT_PREFIX_BYTES": VARIANT_PREFIX_BYTES,
    "COMPARE_MIN": COMPARE_MIN,
    "COMPARE_MAX": COMPARE_MAX,
    "COMPARE_DT_RATIO_MAX": COMPARE_DT_RATIO_MAX,
    "WS_PATH": WS_PATH,
    "FRAME_KIND_POSITIONS": FRAME_KIND_POSITIONS,
    "FRAME_KIND_POSITIONS_Q16": FRAME_KIND_POSITIONS_Q16,
    "Q16_MIN_PARTICLES": Q16_MIN_PARTICLES,
    "Q16_BOX_BYTES": Q16_BOX_BYTES,
    "FRAME_KIND_FLUID": FRAME_KIND_FLUID,
    "FRAME_KIND_RIGID": FRAME_KIND_RIGID,
    "FLUID_LAYERS": list(FLUID_LAYERS),
    "FRAME_HEADER_BYTES": FRAME_HEADER_BYTES,
    "FRAME_OFFSETS": FRAME_OFFSETS,
    "STEPS_PER_FRAME_MAX": STEPS_PER_FRAME_MAX,
    "STEP_COUNT_MAX": STEP_COUNT_MAX,
    "RATE_MIN": RATE_MIN,
    "RATE_MAX": RATE_MAX,
    "RATE_DEFAULT": RATE_DEFAULT,
    "MESH_SHAPES": list(MESH_SHAPES),
    "MESH_SIDES": list(MESH_SIDES),
    "CODE_MAX_CHARS": CODE_MAX_CHARS,
    "CODE_SUFFIX": CODE_SUFFIX,
}
