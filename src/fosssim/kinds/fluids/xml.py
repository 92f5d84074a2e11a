"""The XML of fluid scenes: reading (with located errors) and writing.

The course's elements (spec, "Stable fluids")::

    <simtype type="stable-fluids" advect="0|1" project="0|1"/>   (both default 1)
    <description text="..."/>
    <velocityfieldpattern code="int"/>                            (required)
    <duration time="0.3"/>                                        (required)
    <diffusion diff="0.0001"/>                                    (required)
    <viscosity visc="0.00000001"/>                                (required)

and the extras (all optional; the writer leaves out those at their defaults)::

    <fluidgrid n="64" dt="0.01" iterations="20"/>
    <vorticityconfinement epsilon="0"/>
    <fluiddye x="0.5" y="0.5" radius="0.05" amount="1"/>         (repeated)
    <fluidsource x y radius="0.05" dye="0" u="0" v="0"/>          (repeated)

``fosssim.io.xml.parse_scene`` hands a document here when its ``<simtype>`` says
stable-fluids; the tokenizer and attribute reader are shared with particle scenes.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from fosssim.kinds.fluids.scene import (COURSE_DT, COURSE_ITERATIONS, COURSE_N, DyeBlob,
                                        FluidScene, FluidSource, check_fluid_scene)
from fosssim.scene import Problem, SceneError

if TYPE_CHECKING:
    from fosssim.io.xml import Element, Warn, _Reader

__all__ = ["parse_fluid_scene", "fluid_scene_to_xml", "is_fluid_document", "is_fluid_file"]

_REQUIRED = ("velocityfieldpattern", "duration", "diffusion", "viscosity")
_SINGLETONS = ("simtype", "description", *_REQUIRED, "fluidgrid", "vorticityconfinement")


def is_fluid_document(children: list[Element]) -> bool:
    """Whether the first ``<simtype>`` among the root's children says stable-fluids."""
    for e in children:
        if e.name == "simtype":
            return e.attrs.get("type", "").strip() == "stable-fluids"
    return False


def _switch(r: _Reader, e: Element, name: str) -> bool:
    """advect / project: only "0" and "1" are read (default 1)."""
    raw = e.attrs.get(name)
    if raw is None:
        return True
    s = raw.strip()
    if s not in ("0", "1"):
        r.problem(e, None, name, f"expected 0 or 1, got '{raw}'")
        return True
    return s == "1"


def parse_fluid_scene(root: Element, children: list[Element], file: str,
                      warn: Warn | None) -> FluidScene:
    """The fluid scene of a tokenized document; SceneError naming every problem found."""
    from fosssim.catalogue import Catalogue
    from fosssim.io.xml import _Reader

    r = _Reader(file, warn, Catalogue.builtin())
    try:
        return _read_children(r, root, children, file)
    finally:
        flush = getattr(getattr(r, "warnings", None), "flush", None)
        if flush is not None:  # the reader may collect its warnings to say each kind once
            flush()


def _read_children(r: _Reader, root: Element, children: list[Element], file: str) -> FluidScene:
    data: dict[str, Any] = {"dye": [], "sources": []}
    seen: set[str] = set()
    for e in children:
        name = e.name
        if name in _SINGLETONS:
            if r.first_of_its_kind(e, seen):
                r.index(e, singleton=True)
                _read_singleton(r, e, data)
        elif name == "fluiddye":
            k = r.index(e)
            data["dye"].append(DyeBlob(x=r.number(e, k, "x"), y=r.number(e, k, "y"),
                                       radius=r.number(e, k, "radius", 0.05),
                                       amount=r.number(e, k, "amount", 1.0)))
        elif name == "fluidsource":
            k = r.index(e)
            data["sources"].append(FluidSource(
                x=r.number(e, k, "x"), y=r.number(e, k, "y"),
                radius=r.number(e, k, "radius", 0.05), dye=r.number(e, k, "dye", 0.0),
                u=r.number(e, k, "u", 0.0), v=r.number(e, k, "v", 0.0)))
        else:
            r.warn(f"{file}:{e.line}: <{name}> is not part of a stable-fluids scene; ignored")
    for what in _REQUIRED:
        if what not in seen:
            r.problems.append(Problem(what, None, None, f"the scene has no <{what}> element",
                                      line=root.line, file=file))
    scene = FluidScene(**data)
    unread = {(p.kind, p.index, p.attribute) for p in r.problems}
    problems = []
    for p in check_fluid_scene(scene):
        if (p.kind, p.index, p.attribute) in unread:
            continue  # the value could not be read: said already
        e = r.where.get((p.kind, p.index))
        line = (e.attr_lines.get(p.attribute or "", e.line) if e is not None else None)
        problems.append(Problem(p.kind, p.index, p.attribute, p.message, line=line, file=file))
    if r.problems or problems:
        raise SceneError(r.problems + problems)
    return scene


def _read_singleton(r: _Reader, e: Element, data: dict[str, Any]) -> None:
    name = e.name
    if name == "simtype":
        data["advect"] = _switch(r, e, "advect")
        data["project"] = _switch(r, e, "project")
    elif name == "description":
        data["description"] = e.attrs.get("text", "")
    elif name == "velocityfieldpattern":
        data["pattern"] = r.integer(e, None, "code")
    elif name == "duration":
        data["duration"] = r.number(e, None, "time")
    elif name == "diffusion":
        data["diff"] = r.number(e, None, "diff")
    elif name == "viscosity":
        data["visc"] = r.number(e, None, "visc")
    elif name == "fluidgrid":
        data["n"] = r.integer(e, None, "n", COURSE_N)
        data["dt"] = r.number(e, None, "dt", COURSE_DT)
        data["iterations"] = r.integer(e, None, "iterations", COURSE_ITERATIONS)
    elif name == "vorticityconfinement":
        data["vorticity"] = r.number(e, None, "epsilon", 0.0)


def fluid_scene_to_xml(scene: FluidScene) -> str:
    """The scene as XML; reading it back gives an equal FluidScene."""
    from fosssim.io.xml import _tag

    sim: dict[str, Any] = {"type": "stable-fluids"}
    if not scene.advect:
        sim["advect"] = 0
    if not scene.project:
        sim["project"] = 0
    out = ["<scene>", _tag("simtype", sim)]
    if scene.description:
        out.append(_tag("description", {"text": scene.description}))
    out.append(_tag("velocityfieldpattern", {"code": scene.pattern}))
    out.append(_tag("duration", {"time": scene.duration}))
    out.append(_tag("diffusion", {"diff": scene.diff}))
    out.append(_tag("viscosity", {"visc": scene.visc}))
    if (scene.n, scene.dt, scene.iterations) != (COURSE_N, COURSE_DT, COURSE_ITERATIONS):
        out.append(_tag("fluidgrid", {"n": scene.n, "dt": scene.dt,
                                      "iterations": scene.iterations}))
    if scene.vorticity:
        out.append(_tag("vorticityconfinement", {"epsilon": scene.vorticity}))
    out.extend(_tag("fluiddye", b.model_dump()) for b in scene.dye)
    out.extend(_tag("fluidsource", s.model_dump()) for s in scene.sources)
    out.append("</scene>")
    return "\n".join(out) + "\n"


def is_fluid_file(path: str) -> bool:
    """Whether the scene file at ``path`` is a stable-fluids scene (False when unreadable)."""
    import json
    from pathlib import Path

    from fosssim.io.xml import _Tokens
    try:
        text = Path(path).read_text(encoding="utf-8", errors="replace")
        if Path(path).suffix.lower() == ".json":
            data = json.loads(text)
            return isinstance(data, dict) and data.get("simtype") == "stable-fluids"
        return is_fluid_document(_Tokens(text, path).elements()[1])
    except Exception:  # noqa: BLE001 - the real reader reports what is wrong
        return False
