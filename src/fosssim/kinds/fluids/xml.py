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
from fosssim.kinds import FLUIDS
from fosssim.kinds.reading import (is_kind_document, is_kind_file, raise_located, read_switch,
                                   read_with_reader, require_elements)

if TYPE_CHECKING:
    from fosssim.io.xml import Element, Warn, _Reader

__all__ = ["parse_fluid_scene", "fluid_scene_to_xml", "is_fluid_document", "is_fluid_file"]

_REQUIRED = ("velocityfieldpattern", "duration", "diffusion", "viscosity")
_SINGLETONS = ("simtype", "description", *_REQUIRED, "fluidgrid", "vorticityconfinement")


def is_fluid_document(children: list[Element]) -> bool:
    """Whether the first ``<simtype>`` among the root's children says stable-fluids."""
    return is_kind_document(children, FLUIDS)


def parse_fluid_scene(root: Element, children: list[Element], file: str,
                      warn: Warn | None) -> FluidScene:
    """The fluid scene of a tokenized document; SceneError naming every problem found."""
    return read_with_reader(file, warn, lambda r: _read_children(r, root, children, file))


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
    require_elements(r, root, seen, _REQUIRED, file)
    scene = FluidScene(**data)
    raise_located(r, check_fluid_scene(scene), file)
    return scene


def _read_singleton(r: _Reader, e: Element, data: dict[str, Any]) -> None:
    name = e.name
    if name == "simtype":
        # advect / project: default 1
        data["advect"] = read_switch(r, e, None, "advect", True)
        data["project"] = read_switch(r, e, None, "project", True)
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
    return is_kind_file(path, FLUIDS)
