"""FOSSSim scene XML: a lenient reader (as the original's) and a writer.

The course's files contain things a strict XML parser rejects: attributes with
no space between them (``vx="0"vy="0"``), spaces around ``=`` and inside
values (``py = " 0.6"``). This reader tokenizes tags itself so that it accepts
them, and it keeps line numbers so that every error names the file, line,
element and attribute and says what was expected.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fosssim import catalogue as cat
from fosssim import gcpause
from fosssim.catalogue import Catalogue
from fosssim.scene import (Collision, Color, Edge, ForceSpec, Halfplane,
                           IndexedColor, Integrator, Particle, ParticlePath, Problem, Scene,
                           SceneError, Viewport, check)

# Imported here, not where used: the sandbox's workers import their modules before they
# lose the file system.
from fosssim.kinds.fluids import xml as fluid_xml
from fosssim.kinds.rigid import xml as rigid_xml

if TYPE_CHECKING:
    from fosssim.kinds.fluids.scene import FluidScene
    from fosssim.kinds.rigid.scene import RigidScene

__all__ = ["read_scene", "parse_scene", "write_scene", "scene_to_xml", "update_xml"]

Warn = Callable[[str], None]

# --------------------------------------------------------------------------------------
# tokenizer


@dataclass
class Element:
    name: str
    line: int
    attrs: dict[str, str] = field(default_factory=dict)
    attr_lines: dict[str, int] = field(default_factory=dict)
    start: int = 0  # the tag's text is text[start:end]; closed is False for <x ...> (not />)
    end: int = 0
    closed: bool = True
    # rigid-body elements only: every (value, line) of an attribute given more than once, in
    # order (<rigidbody p="0" p="1" ...>); ``attrs`` keeps the first, as the original does
    repeated: dict[str, list[tuple[str, int]]] = field(default_factory=dict)


_NAME = re.compile(r"[A-Za-z_][\w.\-:]*")
_ATTR = re.compile(r"([A-Za-z_][\w.\-:]*)\s*=\s*(?:\"([^\"]*)\"|'([^']*)')", re.S)
_SPACE = re.compile(r"\s*")
# A start tag written plainly on one line (what scene files are made of): <name a="v" b='w'>
# or .../>, no newline or '>' in a value. `_start_tag` reads such a tag with two regular
# expressions, its attributes all on the tag's line; anything else (and a repeated
# attribute) takes the careful way, which says what is wrong and where. What the plain form
# matches, the careful way reads the same.
_PLAIN_TAG = re.compile(
    r"<([A-Za-z_][\w.\-:]*)((?:[ \t]+[A-Za-z_][\w.\-:]*[ \t]*=[ \t]*"
    r"(?:\"[^\"\n>]*\"|'[^'\n>]*'))*)[ \t]*(/?)>")
_PLAIN_ATTR = re.compile(r"([A-Za-z_][\w.\-:]*)[ \t]*=[ \t]*(?:\"([^\"]*)\"|'([^']*)')")


class _Tokens:
    """Splits a document into the direct children of its root element."""

    def __init__(self, text: str, file: str):
        self.text = text
        self.file = file
        # Lines are counted as the reading goes forward: (a position, newlines before it).
        self._at, self._newlines = 0, 0

    def line(self, pos: int) -> int:
        """The line (from 1) of position ``pos``."""
        if pos < self._at:  # behind the reading (a problem found late): counted afresh
            return 1 + self.text.count("\n", 0, pos)
        self._newlines += self.text.count("\n", self._at, pos)
        self._at = pos
        return 1 + self._newlines

    def fail(self, pos: int, msg: str) -> SceneError:
        return SceneError(Problem("scene", None, None, f"malformed XML: {msg}",
                                  line=self.line(pos), file=self.file))

    def elements(self) -> tuple[Element, list[Element]]:
        """(root, its children); nested grandchildren are flattened into children."""
        text, pos, n = self.text, 0, len(self.text)
        stack: list[Element] = []
        root: Element | None = None
        children: list[Element] = []
        while True:
            lt = text.find("<", pos)
            if lt < 0:
                break
            if text.startswith("<!--", lt):
                end = text.find("-->", lt + 4)
                if end < 0:
                    raise self.fail(lt, "comment '<!--' is never closed with '-->'")
                pos = end + 3
                continue
            if text.startswith("<?", lt):
                end = text.find("?>", lt + 2)
                if end < 0:
                    raise self.fail(lt, "'<?' is never closed with '?>'")
                pos = end + 2
                continue
            if text.startswith("<!", lt):
                end = text.find(">", lt)
                if end < 0:
                    raise self.fail(lt, "'<!' is never closed with '>'")
                pos = end + 1
                continue
            if text.startswith("</", lt):
                m = _NAME.match(text, lt + 2)
                end = text.find(">", lt)
                if m is None or end < 0 or text[m.end():end].strip():
                    raise self.fail(lt, "bad closing tag")
                name = m.group(0)
                if not stack or stack[-1].name != name:
                    expected = f"</{stack[-1].name}>" if stack else "nothing"
                    raise self.fail(lt, f"closing tag </{name}> does not match; expected {expected}")
                stack.pop()
                pos = end + 1
                continue
            elem, pos, self_closing = self._start_tag(lt)
            if root is None:
                root = elem
            elif not stack:
                raise self.fail(lt, f"<{elem.name}> after the root element <{root.name}> was closed")
            else:
                children.append(elem)
            if not self_closing:
                stack.append(elem)
        if root is None:
            raise SceneError(Problem("scene", None, None, "no <scene> element found (empty file?)",
                                     line=1, file=self.file))
        if stack:
            raise self.fail(n, f"<{stack[-1].name}> (line {stack[-1].line}) is never closed")
        return root, children

    def _start_tag(self, lt: int) -> tuple[Element, int, bool]:
        plain = _PLAIN_TAG.match(self.text, lt)
        if plain is not None:
            line = self.line(lt)
            # (name, "-quoted value, '-quoted value): the one not matched is "", as is an
            # empty value of either, so "d or s" is the value
            attrs = {n: d or s for n, d, s in _PLAIN_ATTR.findall(plain.group(2))}
            if len(attrs) == plain.group(2).count("="):  # (values hold no '='? else: careful)
                closed = plain.group(3) == "/"
                elem = Element(plain.group(1), line, attrs, dict.fromkeys(attrs, line),
                               start=lt, end=plain.end(), closed=closed)
                return elem, plain.end(), closed
        return self._careful_start_tag(lt)

    def _careful_start_tag(self, lt: int) -> tuple[Element, int, bool]:
        text = self.text
        m = _NAME.match(text, lt + 1)
        if m is None:
            raise self.fail(lt, "'<' is not followed by an element name")
        elem = Element(m.group(0), self.line(lt), start=lt)
        pos = m.end()
        while True:
            pos = _SPACE.match(text, pos).end()  # type: ignore[union-attr]
            if text.startswith("/>", pos):
                elem.end = pos + 2
                return elem, pos + 2, True
            if text.startswith(">", pos):
                elem.end, elem.closed = pos + 1, False
                return elem, pos + 1, False
            if pos >= len(text):
                raise self.fail(lt, f"<{elem.name}> is never closed with '>' or '/>'")
            a = _ATTR.match(text, pos)
            if a is None:
                bad = re.match(r"[^\s>]*", text[pos:]).group(0)  # type: ignore[union-attr]
                raise self.fail(pos, f"in <{elem.name}>: expected name=\"value\", got '{bad[:30]}'")
            name = a.group(1)
            value = a.group(2) if a.group(2) is not None else a.group(3)
            if name in elem.attrs:
                if not elem.name.startswith("rigidbody"):
                    raise self.fail(pos, f"in <{elem.name}>: attribute '{name}' given twice")
                # The original reads a body's vertices as a repeated attribute p
                elem.repeated.setdefault(name, [(elem.attrs[name], elem.attr_lines[name])]).append(
                    (value, self.line(pos)))
            else:
                elem.attrs[name] = value
                elem.attr_lines[name] = self.line(pos)
            pos = a.end()


# --------------------------------------------------------------------------------------
# reading attributes


class _Warnings:
    """Warnings said once per kind: the first with its line, then how many more there were.

    A file with 200,000 unknown elements gets one line about them, not 200,000.
    """

    def __init__(self, file: str, warn: Warn):
        self.prefix = f"{file}:"
        self.out = warn
        self.kinds: dict[str, list[Any]] = {}  # text without location -> [first, count, last line]

    def add(self, msg: str) -> None:
        line, text = "", msg
        if msg.startswith(self.prefix):
            line, _, text = msg[len(self.prefix):].partition(": ")
        seen = self.kinds.get(text)
        if seen is None:
            self.kinds[text] = [msg, 1, line]
        else:
            seen[1] += 1
            seen[2] = line

    def flush(self) -> None:
        for first, count, last in self.kinds.values():
            more = "" if count == 1 else f" (and {count - 1:,} more like it, the last at line {last})"
            self.out(first + more)
        self.kinds.clear()


class _Reader:
    def __init__(self, file: str, warn: Warn | None, catalogue: Catalogue):
        self.file = file
        self.catalogue = catalogue
        self.problems: list[Problem] = []
        self.warnings = _Warnings(file, warn or (lambda msg: None))
        self.warn = self.warnings.add
        self.counters: dict[str, int] = {}
        # (kind, index) -> element, to put line numbers on problems found later
        self.where: dict[tuple[str, int | None], Element] = {}

    def first_of_its_kind(self, e: Element, seen: set[str]) -> bool:
        """Whether ``e`` is the first element of its name (added to ``seen``); a second one
        is ignored, as the original ignores it, with a warning."""
        if e.name in seen:
            self.warn(f"{self.file}:{e.line}: a second <{e.name}> is ignored; the first one counts")
            return False
        seen.add(e.name)
        return True

    def index(self, e: Element, singleton: bool = False) -> int | None:
        if singleton:
            self.where[(e.name, None)] = e
            return None
        k = self.counters.get(e.name, 0)
        self.counters[e.name] = k + 1
        self.where[(e.name, k)] = e
        return k

    def problem(self, e: Element, k: int | None, attr: str | None, msg: str) -> None:
        line = e.attr_lines.get(attr, e.line) if attr else e.line
        self.problems.append(Problem(e.name, k, attr, msg, line=line, file=self.file))

    def number(self, e: Element, k: int | None, name: str,
               default: float | None = None) -> float:
        raw = e.attrs.get(name)
        if raw is None:
            if default is None:
                self.problem(e, k, name, "required attribute is missing")
                return math.nan
            return default
        value, reason = read_number(raw)
        if reason:
            self.problem(e, k, name, reason)
        return value

    def integer(self, e: Element, k: int | None, name: str, default: int | None = None) -> int:
        raw = e.attrs.get(name)
        if raw is None and default is not None:
            return default
        value = self.number(e, k, name)
        if not math.isfinite(value):  # already reported; int() of it would overflow
            return -1
        if value != int(value):
            self.problem(e, k, name, f"expected a whole number, got '{raw}'")
            return -1
        return int(value)

    def flag(self, e: Element, k: int | None, name: str) -> bool:
        raw = e.attrs.get(name)
        if raw is None:
            self.problem(e, k, name, "required attribute is missing (0 or 1)")
            return False
        s = raw.strip().lower()
        if s in ("1", "true"):
            return True
        if s in ("0", "false"):
            return False
        self.problem(e, k, name, f"expected 0 or 1, got '{raw}'")
        return False

    def text(self, e: Element, k: int | None, name: str, default: str | None = None) -> str:
        raw = e.attrs.get(name)
        if raw is None:
            if default is None:
                self.problem(e, k, name, "required attribute is missing")
                return ""
            return default
        return raw.strip()


# A number as the original's C++ reads one: ASCII digits, an optional sign, point and
# exponent. Python's float() also takes '1_000', full-width digits, 'infinity' and 'nan';
# those are refused here with the reason, so a scene means the same in both programs.
_DECIMAL = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_MAX_NUMBER_TEXT = 400


def read_number(raw: str) -> tuple[float, str]:
    """(value, "") for a finite decimal number, else (NaN, the reason it is refused)."""
    if len(raw) <= _MAX_NUMBER_TEXT and _DECIMAL.fullmatch(raw) is not None:  # the usual
        value = float(raw)
        if math.isfinite(value):
            return value, ""
    text = raw.strip()
    shown = raw if len(raw) <= 40 else raw[:40] + "..."
    if len(text) > _MAX_NUMBER_TEXT:
        return math.nan, f"expected a number, got {len(text)} characters ('{shown}')"
    if _DECIMAL.fullmatch(text) is None:
        if text.lower().lstrip("+-") in ("inf", "infinity", "nan"):
            return math.nan, f"expected a finite number, got '{raw}'"
        if "_" in text:
            return math.nan, f"expected a number, got '{shown}' (no '_' between digits)"
        if not text.isascii():
            return math.nan, (f"expected a number, got '{shown}' (only the ASCII digits 0-9, "
                              "sign, '.' and exponent)")
        return math.nan, f"expected a number, got '{shown}'"
    value = float(text)
    if not math.isfinite(value):
        return math.nan, f"expected a finite number, got '{shown}' (too large for a float64)"
    return value, ""


def _rgb(r: _Reader, e: Element, k: int | None) -> dict[str, float]:
    return {c: r.number(e, k, c) for c in ("r", "g", "b")}


_OTHER_THEME_PREFIXES = {"rigidbody": "rigid-body", "fluid": "fluid", "stablefluid": "fluid"}
_SINGLETONS = ("duration", "integrator", "maxsimfreq", "description", "viewport",
               "backgroundcolor", "collision", "collisiondetection", "simtype")


@gcpause.paused()  # half a million small objects for a large scene
def parse_scene(text: str, file: str = "<string>", warn: Warn | None = None,
                catalogue: Catalogue | None = None) -> Scene | FluidScene | RigidScene:
    """Parse scene XML text; raise :class:`SceneError` naming every problem found.

    Force elements are those of ``catalogue`` (default: ``fosssim.catalogue.default()``).
    A ``<simtype type="stable-fluids">`` document is a fluid scene (``FluidScene``), a
    ``<simtype type="rigid-body">`` one a rigid-body scene (``RigidScene``).
    """
    known = catalogue if catalogue is not None else cat.default()
    root, children = _Tokens(text, file).elements()
    if root.name != "scene":
        raise SceneError(Problem(root.name, None, None,
                                 f"the root element must be <scene>, got <{root.name}>",
                                 line=root.line, file=file))
    if fluid_xml.is_fluid_document(children):  # the kinds are chosen by <simtype>
        return fluid_xml.parse_fluid_scene(root, children, file, warn)
    if rigid_xml.is_rigid_document(children):
        return rigid_xml.parse_rigid_scene(root, children, file, warn)
    r = _Reader(file, warn, known)
    try:
        return _read_children(r, root, children, file, known)
    finally:
        r.warnings.flush()


def _read_children(r: _Reader, root: Element, children: list[Element], file: str,
                   known: Catalogue) -> Scene:
    """The scene the root's children describe; SceneError with every problem found."""
    data: dict[str, Any] = {"particles": [], "edges": [], "halfplanes": [], "forces": [],
                            "particlecolors": [], "edgecolors": [], "halfplanecolors": [],
                            "particlepaths": [], "tags": []}
    forces: list[tuple[Element, int]] = []
    seen: set[str] = set()
    for e in children:
        name = e.name
        if name in _SINGLETONS:
            if r.first_of_its_kind(e, seen):
                _read_singleton(r, e, data)
        elif name == "particle":
            k = r.index(e)
            data["particles"].append(Particle(
                m=r.number(e, k, "m"), px=r.number(e, k, "px"), py=r.number(e, k, "py"),
                vx=r.number(e, k, "vx"), vy=r.number(e, k, "vy"), fixed=r.flag(e, k, "fixed"),
                radius=r.number(e, k, "radius", 0.1)))
        elif name == "edge":
            k = r.index(e)
            data["edges"].append(Edge(i=r.integer(e, k, "i"), j=r.integer(e, k, "j"),
                                      radius=r.number(e, k, "radius", 0.015)))
        elif name == "halfplane":
            k = r.index(e)
            data["halfplanes"].append(Halfplane(**{a: r.number(e, k, a)
                                                   for a in ("px", "py", "nx", "ny")}))
        elif name in ("particlecolor", "edgecolor", "halfplanecolor"):
            k = r.index(e)
            data[name + "s"].append(IndexedColor(i=r.integer(e, k, "i"), **_rgb(r, e, k)))
        elif name == "particlepath":
            k = r.index(e)
            data["particlepaths"].append(ParticlePath(
                i=r.integer(e, k, "i"), duration=r.number(e, k, "duration"), **_rgb(r, e, k)))
        elif name == "scenetag":
            r.index(e)
            data["tags"].append(r.text(e, None, "tag", ""))
        elif known.force_class(name) is not None:
            forces.append((e, r.index(e)))  # type: ignore[arg-type]
        else:
            theme = next((t for p, t in _OTHER_THEME_PREFIXES.items() if name.startswith(p)), None)
            if theme == "fluid":
                r.index(e)
                r.problem(e, None, None, f"<{name}> belongs to stable-fluids scenes "
                          '(<simtype type="stable-fluids"/>), not to a particle system')
            elif theme is not None:
                r.index(e)
                r.problem(e, None, None, f"<{name}> belongs to {theme} scenes "
                          f'(<simtype type="{theme}"/>), not to a particle system')
            else:
                r.warn(f"{file}:{e.line}: unknown element <{name}> is ignored")
    for what in ("integrator", "duration"):
        if what not in seen:
            r.problems.append(Problem(what, None, None, f"the scene has no <{what}> element",
                                      line=root.line, file=file))
    scene = Scene(**data)
    scene.forces = [_read_force(r, e, k, scene) for e, k in forces]
    # The rules the scene breaks are reported with what could not be read, at once; a rule
    # about a value that could not be read (it stands in as NaN or -1) would only repeat it.
    unread = {(p.kind, p.index, p.attribute) for p in r.problems}
    problems = [_locate(r, p) for p in check(scene, known) if (p.kind, p.index, p.attribute) not in unread]
    if r.problems or problems:
        raise SceneError(r.problems + problems)
    return scene


def _read_singleton(r: _Reader, e: Element, data: dict[str, Any]) -> None:
    name = e.name
    r.index(e, singleton=True)
    if name == "duration":
        data["duration"] = r.number(e, None, "time")
    elif name == "integrator":
        data["integrator"] = Integrator(type=r.text(e, None, "type"), dt=r.number(e, None, "dt"))
    elif name == "maxsimfreq":
        data["maxsimfreq"] = r.number(e, None, "max", 100.0)
    elif name == "description":
        data["description"] = e.attrs.get("text", "")
    elif name == "viewport":
        data["viewport"] = Viewport(**{a: r.number(e, None, a) for a in ("cx", "cy", "size")})
    elif name == "backgroundcolor":
        data["backgroundcolor"] = Color(**_rgb(r, e, None))
    elif name == "collision":
        t = r.text(e, None, "type")  # an unknown type is reported by check()
        d = Collision.defaults(t)
        data["collision"] = Collision(
            type=t, COR=r.number(e, None, "COR", float(d["COR"])),
            k=r.number(e, None, "k", float(d["k"])),
            thickness=r.number(e, None, "thickness", float(d["thickness"])),
            maxiters=r.integer(e, None, "maxiters", int(d["maxiters"])))
    elif name == "collisiondetection":
        data["collisiondetection"] = r.text(e, None, "type", "allpairs")
    elif name == "simtype":
        data["simtype"] = r.text(e, None, "type", "particle-system")


def _read_force(r: _Reader, e: Element, k: int, scene: Scene) -> ForceSpec:
    cls = r.catalogue.force_class(e.name)
    assert cls is not None
    params: dict[str, Any] = {}
    known = {p.name for p in cls.params}
    for attr in e.attrs:
        if attr not in known:
            r.warn(f"{r.file}:{e.attr_lines[attr]}: <{e.name}> attribute '{attr}' is not used "
                   f"(expected {', '.join(p.name for p in cls.params)})")
    for p in cls.params:
        if p.name not in e.attrs:
            if p.required:
                r.problem(e, k, p.name, "required attribute is missing")
            continue
        if p.kind in ("particle", "edge", "int"):
            params[p.name] = r.integer(e, k, p.name)
        else:
            params[p.name] = r.number(e, k, p.name)
    return ForceSpec(type=e.name, **cls.fill_defaults(params, scene))


def _locate(r: _Reader, p: Problem) -> Problem:
    e = r.where.get((p.kind, p.index)) or r.where.get((p.kind, None))
    if e is None:
        return Problem(p.kind, p.index, p.attribute, p.message, line=None, file=r.file)
    line = e.attr_lines.get(p.attribute, e.line) if p.attribute else e.line
    return Problem(p.kind, p.index, p.attribute, p.message, line=line, file=r.file)


def read_scene(path: str | Path, warn: Warn | None = None,
               catalogue: Catalogue | None = None) -> Scene | FluidScene | RigidScene:
    """Read a scene file; raise :class:`SceneError` (naming the file) on any problem."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise SceneError(Problem("scene", None, None, f"cannot read {path}: {exc.strerror}",
                                 file=str(path))) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    return parse_scene(text, str(path), warn, catalogue)


# --------------------------------------------------------------------------------------
# writing


def _num(x: float | int | bool) -> str:
    if isinstance(x, bool):
        return "1" if x else "0"
    if isinstance(x, int):
        return str(x)
    return repr(float(x))  # shortest text that reads back to the same float


def _tag(name: str, attrs: dict[str, Any]) -> str:
    parts = []
    for k, v in attrs.items():
        s = v if isinstance(v, str) else _num(v)
        s = s.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")
        parts.append(f'{k}="{s}"')
    return f"  <{name} {' '.join(parts)}/>"


def scene_to_xml(scene: Scene | FluidScene | RigidScene) -> str:
    """The scene as FOSSSim XML; reading it back gives an equal Scene."""
    if scene.simtype == "stable-fluids":
        return fluid_xml.fluid_scene_to_xml(scene)  # type: ignore[arg-type]
    if scene.simtype == "rigid-body":
        return rigid_xml.rigid_scene_to_xml(scene)  # type: ignore[arg-type]
    out = ["<scene>"]
    if scene.description:
        out.append(_tag("description", {"text": scene.description}))
    if scene.simtype != "particle-system":
        out.append(_tag("simtype", {"type": scene.simtype}))
    out.extend(_tag("scenetag", {"tag": t}) for t in scene.tags)
    out.append(_tag("duration", {"time": scene.duration}))
    out.append(_tag("integrator", {"type": scene.integrator.type, "dt": scene.integrator.dt}))
    out.append(_tag("maxsimfreq", {"max": scene.maxsimfreq}))
    if scene.viewport is not None:
        out.append(_tag("viewport", scene.viewport.model_dump()))
    if scene.backgroundcolor is not None:
        out.append(_tag("backgroundcolor", scene.backgroundcolor.model_dump()))
    if scene.collision is not None:
        out.append(_tag("collision", scene.collision.model_dump()))
    if scene.collisiondetection != "allpairs":
        out.append(_tag("collisiondetection", {"type": scene.collisiondetection}))
    out.append("")
    for p in scene.particles:
        out.append(_tag("particle", {"m": p.m, "px": p.px, "py": p.py, "vx": p.vx, "vy": p.vy,
                                     "fixed": p.fixed, "radius": p.radius}))
    for e in scene.edges:
        out.append(_tag("edge", e.model_dump()))
    for h in scene.halfplanes:
        out.append(_tag("halfplane", h.model_dump()))
    for f in scene.forces:
        out.append(_tag(f.type, f.params))
    for name in ("particlecolor", "edgecolor", "halfplanecolor", "particlepath"):
        for item in getattr(scene, name + "s"):
            out.append(_tag(name, item.model_dump()))
    out.append("</scene>")
    return "\n".join(out) + "\n"


def write_scene(scene: Scene | FluidScene | RigidScene, path: str | Path) -> None:
    """Write atomically: a failure leaves any existing file as it was."""
    from fosssim.io.files import write_atomic
    write_atomic(Path(path), scene_to_xml(scene).encode("utf-8"))


# --------------------------------------------------------------------------------------
# rewriting a file in place


_LISTS = {"particle": "particles", "edge": "edges", "halfplane": "halfplanes",
          "particlecolor": "particlecolors", "edgecolor": "edgecolors",
          "halfplanecolor": "halfplanecolors", "particlepath": "particlepaths"}


def _singleton_attrs(scene: Scene, name: str) -> dict[str, Any] | None:
    """The attributes ``scene_to_xml`` writes for a singleton element; None: none is written."""
    if name == "duration":
        return {"time": scene.duration}
    if name == "integrator":
        return {"type": scene.integrator.type, "dt": scene.integrator.dt}
    if name == "maxsimfreq":
        return {"max": scene.maxsimfreq}
    if name == "description":
        return {"text": scene.description} if scene.description else None
    if name == "simtype":
        return {"type": scene.simtype} if scene.simtype != "particle-system" else None
    if name == "collisiondetection":
        return {"type": scene.collisiondetection} if scene.collisiondetection != "allpairs" else None
    value = getattr(scene, name, None)
    return value.model_dump() if value is not None else None


def _item_tag(name: str, item: Any) -> str:
    if name == "particle":
        return _tag(name, {"m": item.m, "px": item.px, "py": item.py, "vx": item.vx,
                           "vy": item.vy, "fixed": item.fixed, "radius": item.radius})
    if isinstance(item, ForceSpec):
        return _tag(item.type, item.params)
    return _tag(name, item.model_dump())


def update_xml(old_text: str, scene: Scene, catalogue: Catalogue | None = None) -> str:
    """``scene`` as XML, written over ``old_text`` (the file it replaces) with the least change.

    Elements whose part of the scene did not change keep their text as it was (spacing,
    attribute order, number spellings), and so do comments and everything between
    elements; changed ones are rewritten, new ones added after the last of their kind,
    removed ones dropped. When the old text cannot be matched to the scene element by
    element (it does not read, or holds elements inside others), or the result would not
    read back as ``scene``, the whole scene is written afresh (``scene_to_xml``).
    """
    if scene.simtype != "particle-system":  # other kinds are written afresh
        return scene_to_xml(scene)
    try:
        return _update(old_text, scene, catalogue)
    except SceneError:
        return scene_to_xml(scene)


def _update(old_text: str, scene: Scene, catalogue: Catalogue | None) -> str:
    from fosssim.io.json import scene_to_dict
    known = catalogue if catalogue is not None else cat.default()
    old = parse_scene(old_text, catalogue=known)
    if old.simtype != "particle-system":
        return scene_to_xml(scene)
    root, children = _Tokens(old_text, "<old>").elements()
    if not all(e.closed for e in children):
        return scene_to_xml(scene)
    edits: list[tuple[int, int, str]] = []  # (start, end, replacement) in old_text
    by_kind: dict[str, list[Element]] = {}
    forces: list[Element] = []
    for e in children:
        if known.force_class(e.name) is not None:
            forces.append(e)
        else:
            by_kind.setdefault(e.name, []).append(e)
    for name in _SINGLETONS:
        elems = by_kind.get(name, [])
        attrs = _singleton_attrs(scene, name)
        if _singleton_attrs(old, name) == attrs:  # unchanged, whether written or a default
            continue
        if elems:
            edits.append((elems[0].start, elems[0].end, "" if attrs is None else _tag(name, attrs).strip()))
        elif attrs is not None:
            edits.append(_insert_after(old_text, children[0] if children else None, root,
                                       _tag(name, attrs)))
    for name, attr in _LISTS.items():
        # a kind the file lacks is added after its last element
        _list_edits(old_text, root, by_kind.get(name, []) or children[-1:],
                    getattr(old, attr), getattr(scene, attr), name, edits, bool(by_kind.get(name)))
    _list_edits(old_text, root, forces or children[-1:], old.forces, scene.forces, "", edits,
                bool(forces))
    text = old_text
    for start, end, new in sorted(edits, key=lambda e: (e[0], e[1]), reverse=True):
        text = text[:start] + new + text[end:]
    if scene_to_dict(parse_scene(text, catalogue=known)) != scene_to_dict(scene):
        return scene_to_xml(scene)
    return text


def _list_edits(text: str, root: Element, elems: list[Element], old: list[Any], new: list[Any],
                name: str, edits: list[tuple[int, int, str]], own: bool) -> None:
    """Edits turning the elements of one list (``old``, at ``elems``) into ``new``."""
    mine = elems if own else []
    for k, item in enumerate(new):
        tag = _item_tag(name, item)
        if k < len(mine):
            if k >= len(old) or old[k] != item:
                edits.append((mine[k].start, mine[k].end, tag.strip()))
        else:
            anchor = mine[-1] if mine else (elems[-1] if elems else None)
            start, end, extra = _insert_after(text, anchor, root, tag)
            edits.append((start, end, extra))
    for e in mine[len(new):]:
        edits.append(_remove_line(text, e))


def _insert_after(text: str, anchor: Element | None, root: Element, tag: str) -> tuple[int, int, str]:
    """An edit putting ``tag`` on a line of its own after ``anchor`` (or after <scene>)."""
    at = anchor.end if anchor is not None else root.end
    return at, at, "\n" + tag


def _remove_line(text: str, e: Element) -> tuple[int, int, str]:
    """An edit dropping element ``e``, and its line when nothing else is on it."""
    line_start = text.rfind("\n", 0, e.start) + 1
    line_end = text.find("\n", e.end)
    line_end = len(text) if line_end < 0 else line_end
    if not text[line_start:e.start].strip() and not text[e.end:line_end].strip():
        return line_start, min(line_end + 1, len(text)), ""
    return e.start, e.end, ""
