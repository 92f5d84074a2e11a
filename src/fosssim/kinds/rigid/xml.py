"""The XML of rigid-body scenes: reading (with located errors) and writing.

The course's elements (spec, "Rigid bodies")::

    <simtype type="rigid-body"/>
    <description text="..."/>
    <duration time="1.0"/>                                              (required)
    <maxsimfreq max="100"/>
    <viewport cx cy size/>
    <rigidbodyintegrator type="explicit-euler|symplectic-euler" dt/>    (required)
    <rigidbodyvertex x y m/>                                            (repeated)
    <rigidbody p="0" p="1" ... vx vy omega r fixed="0"/>                (repeated)
    <rigidbodygravityforce fx fy/>
    <rigidbodyspringforce i pix piy j pjx pjy k l0/>
    <rigidbodywindforce beta fx fy pointsperedge/>
    <rigidbodycollisionhandling detection="all-pairs" response="lcp"/>

A body lists its vertices as the REPEATED attribute ``p``, in order, as the
original reads it (a standard XML parser refuses repeated attributes): the
shared tokenizer (``fosssim.io.xml``) keeps every occurrence of an attribute
given more than once on a ``rigidbody...`` element in ``Element.repeated``;
for every other attribute the first occurrence counts, as in the original.
``fosssim.io.xml.parse_scene`` hands a document here when its ``<simtype>``
says rigid-body.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from fosssim.kinds.rigid.scene import (RigidBody, RigidCollision, RigidGravity, RigidScene,
                                       RigidSpring, RigidVertex, RigidWind, check_rigid_scene)
from fosssim.kinds import RIGID
from fosssim.kinds.reading import (is_kind_document, is_kind_file, raise_located, read_switch,
                                   read_with_reader, require_elements)
from fosssim.scene import Problem, Viewport

if TYPE_CHECKING:
    from fosssim.io.xml import Element, Warn, _Reader

__all__ = ["parse_rigid_scene", "rigid_scene_to_xml", "is_rigid_document", "is_rigid_file"]

_REQUIRED = ("duration", "rigidbodyintegrator")
_SINGLETONS = ("simtype", "description", "maxsimfreq", "viewport", "rigidbodycollisionhandling",
               *_REQUIRED)
_SPRING_INTS = ("i", "j")
_SPRING_NUMBERS = ("pix", "piy", "pjx", "pjy", "k", "l0")


def is_rigid_document(children: list[Element]) -> bool:
    """Whether the first ``<simtype>`` among the root's children says rigid-body."""
    return is_kind_document(children, RIGID)


def parse_rigid_scene(root: Element, children: list[Element], file: str,
                      warn: Warn | None) -> RigidScene:
    """The rigid-body scene of a tokenized document; SceneError naming every problem found."""
    return read_with_reader(file, warn, lambda r: _read_children(r, root, children, file))


def _vertex_list(r: _Reader, e: Element, k: int | None) -> list[int]:
    """The body's vertex indices: every ``p`` in order, each a whole number."""
    occurrences = e.repeated.get("p") or (
        [(e.attrs["p"], e.attr_lines["p"])] if "p" in e.attrs else [])
    if not occurrences:
        r.problem(e, k, "p", 'required attribute is missing: a body lists its vertices as '
                  'p="index" p="index" ... (at least 2)')
        return []
    from fosssim.io.xml import read_number
    out: list[int] = []
    for n, (raw, line) in enumerate(occurrences):
        value, reason = read_number(raw)
        if not reason and value != int(value):
            reason = f"expected a whole number, got '{raw}'"
        if reason:
            r.problems.append(Problem(e.name, k, "p", f"vertex {n} of the body: {reason}",
                                      line=line, file=r.file))
            out.append(-1)
        else:
            out.append(int(value))
    return out


def _read_children(r: _Reader, root: Element, children: list[Element], file: str) -> RigidScene:
    data: dict[str, Any] = {"vertices": [], "bodies": [], "gravity": [], "springs": [],
                            "winds": []}
    seen: set[str] = set()
    for e in children:
        name = e.name
        if name in _SINGLETONS:
            if r.first_of_its_kind(e, seen):
                r.index(e, singleton=True)
                _read_singleton(r, e, data)
        elif name == "rigidbodyvertex":
            k = r.index(e)
            data["vertices"].append(RigidVertex(**{a: r.number(e, k, a) for a in ("x", "y", "m")}))
        elif name == "rigidbody":
            k = r.index(e)
            data["bodies"].append(RigidBody(
                vertices=_vertex_list(r, e, k), vx=r.number(e, k, "vx"), vy=r.number(e, k, "vy"),
                omega=r.number(e, k, "omega"), r=r.number(e, k, "r"),
                fixed=read_switch(r, e, k, "fixed", False)))
        elif name == "rigidbodygravityforce":
            k = r.index(e)
            data["gravity"].append(RigidGravity(fx=r.number(e, k, "fx"), fy=r.number(e, k, "fy")))
        elif name == "rigidbodyspringforce":
            k = r.index(e)
            data["springs"].append(RigidSpring(
                **{a: r.integer(e, k, a) for a in _SPRING_INTS},
                **{a: r.number(e, k, a) for a in _SPRING_NUMBERS}))
        elif name == "rigidbodywindforce":
            k = r.index(e)
            data["winds"].append(RigidWind(
                beta=r.number(e, k, "beta"), fx=r.number(e, k, "fx"), fy=r.number(e, k, "fy"),
                pointsperedge=r.integer(e, k, "pointsperedge")))
        else:
            r.warn(f"{file}:{e.line}: <{name}> is not part of a rigid-body scene; ignored")
        for attr, occurrences in e.repeated.items():
            if attr != "p" or name != "rigidbody":
                r.warn(f"{file}:{occurrences[1][1]}: <{name}> attribute '{attr}' is given "
                       f"{len(occurrences)} times; the first one counts")
    require_elements(r, root, seen, _REQUIRED, file)
    scene = RigidScene(**data)
    raise_located(r, check_rigid_scene(scene), file, _line_of_p)
    return scene


def _line_of_p(e: Element, p: Problem, line: int | None) -> int | None:
    """A body's ``p`` problem: the line of the index it names (bodies can span lines)."""
    if p.kind == "rigidbody" and p.attribute == "p":
        return _line_of_index(e, p.message, line)
    return line


def _line_of_index(e: Element, message: str, line: int | None) -> int | None:
    """The line of the ``p`` an out-of-range message names (bodies can span lines)."""
    import re
    m = re.match(r"vertex index (-?\d+) ", message)
    if m is None:
        return line
    for raw, at in e.repeated.get("p", []):
        if raw.strip() == m.group(1):
            return at
    return line


def _read_singleton(r: _Reader, e: Element, data: dict[str, Any]) -> None:
    name = e.name
    if name == "description":
        data["description"] = e.attrs.get("text", "")
    elif name == "duration":
        data["duration"] = r.number(e, None, "time")
    elif name == "maxsimfreq":
        data["maxsimfreq"] = r.number(e, None, "max", 100.0)
    elif name == "viewport":
        data["viewport"] = Viewport(**{a: r.number(e, None, a) for a in ("cx", "cy", "size")})
    elif name == "rigidbodyintegrator":
        data["integrator"] = r.text(e, None, "type")
        data["dt"] = r.number(e, None, "dt")
    elif name == "rigidbodycollisionhandling":
        data["collision"] = RigidCollision(detection=r.text(e, None, "detection", "all-pairs"),
                                           response=r.text(e, None, "response"))


def rigid_scene_to_xml(scene: RigidScene) -> str:
    """The scene as XML (the course's elements); reading it back gives an equal RigidScene."""
    from fosssim.io.xml import _num, _tag

    out = ["<scene>", _tag("simtype", {"type": "rigid-body"})]
    if scene.description:
        out.append(_tag("description", {"text": scene.description}))
    out.append(_tag("duration", {"time": scene.duration}))
    out.append(_tag("maxsimfreq", {"max": scene.maxsimfreq}))
    if scene.viewport is not None:
        out.append(_tag("viewport", scene.viewport.model_dump()))
    out.append(_tag("rigidbodyintegrator", {"type": scene.integrator, "dt": scene.dt}))
    if scene.collision is not None:
        out.append(_tag("rigidbodycollisionhandling", scene.collision.model_dump()))
    out.extend(_tag("rigidbodyvertex", v.model_dump()) for v in scene.vertices)
    for b in scene.bodies:
        # repeated p: a dict cannot hold it, so the indices are written ahead of the rest
        ps = " ".join(f'p="{_num(i)}"' for i in b.vertices)
        rest = _tag("rigidbody", {"vx": b.vx, "vy": b.vy, "omega": b.omega, "r": b.r,
                                  "fixed": b.fixed}).strip()[len("<rigidbody "):]
        out.append(f"  <rigidbody {ps} {rest}")
    out.extend(_tag("rigidbodygravityforce", g.model_dump()) for g in scene.gravity)
    out.extend(_tag("rigidbodyspringforce", s.model_dump()) for s in scene.springs)
    out.extend(_tag("rigidbodywindforce", w.model_dump()) for w in scene.winds)
    out.append("</scene>")
    return "\n".join(out) + "\n"


def is_rigid_file(path: str) -> bool:
    """Whether the scene file at ``path`` is a rigid-body scene (False when unreadable)."""
    return is_kind_file(path, RIGID)
