"""Fuzzing the scene readers: whatever the text, the answer is a Scene or a SceneError.

Inputs are valid scenes (the demos, a spring pair) with random edits: characters,
fragments of tags and comments, numbers in every spelling a reader may meet (inf, 1e400,
full-width digits, underscores), and for JSON whole values replaced at random places.
Any other exception (OverflowError, RecursionError, TypeError...) fails.
"""

from __future__ import annotations

import json
from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fosssim.demos import DEMOS, load_demo
from fosssim.io.json import parse_scene_json, scene_to_dict
from fosssim.io.xml import parse_scene, scene_to_xml
from fosssim.scene import SceneError

_BASES = [load_demo(n) for n in list(DEMOS)[:3]]
_XML = [scene_to_xml(s) for s in _BASES]
_JSON = [scene_to_dict(s) for s in _BASES]

_NUMBERS = ["inf", "-inf", "nan", "Infinity", "1e400", "-1e400", "1e-400", "1_000", "\uff11",
            "\u0661", "0x10", "1e", ".", "-", "+.5e-3", "9" * 500, " 1 ", "1.5"]
_FRAGMENTS = (list('<>/="\' !-?abcdefijklmnpstxyz0123456789.eE+-_\n\t') + _NUMBERS
              + ["<!--", "-->", "<?", "?>", "<!", "<scene>", "</scene>", "</", "/>",
                 '<edge i="0" j="1"/>', '<springforce edge="0" k="1" l0="1"/>',
                 '<particle m="1" px="0" py="0" vx="0" vy="0" fixed="0"/>',
                 '<collision type="hybrid"/>', "<foo>", "</foo>"])

_settings = settings(max_examples=300, deadline=None, derandomize=True, database=None,
                     suppress_health_check=list(HealthCheck))


def _quiet(msg: str) -> None:
    pass


@_settings
@given(st.sampled_from(_XML),
       st.lists(st.tuples(st.floats(0, 1), st.integers(0, 8),
                          st.lists(st.sampled_from(_FRAGMENTS), max_size=4).map("".join)),
                max_size=5))
def test_the_xml_reader_answers_every_text_with_a_scene_or_a_scene_error(
        text: str, edits: list[tuple[float, int, str]]) -> None:
    for where, cut, insert in edits:
        i = int(where * len(text))
        text = text[:i] + insert + text[i + cut:]
    try:
        parse_scene(text, "fuzz.xml", warn=_quiet)
    except SceneError as exc:
        assert exc.problems and all(p.message for p in exc.problems)


@_settings
@given(st.sampled_from(["1", "i", "j", "edge", "m", "px", "dt", "time", "k", "maxiters", "r"]),
       st.sampled_from(_NUMBERS))
def test_every_spelling_of_a_number_in_every_attribute(attr: str, number: str) -> None:
    head = ('<scene><duration time="1"/><integrator type="explicit-euler" dt="0.01"/>'
            '<particle m="1" px="0" py="0" vx="0" vy="0" fixed="0"/>'
            '<particle m="1" px="1" py="0" vx="0" vy="0" fixed="0"/><edge i="0" j="1"/>'
            '<springforce edge="0" k="1" l0="1"/><collision type="hybrid" maxiters="3"/>'
            '<particlecolor i="0" r="1" g="0" b="0"/></scene>')
    text = head.replace(f'{attr}="', f'{attr}="{number}', 1)
    try:
        parse_scene(text, "fuzz.xml", warn=_quiet)
    except SceneError as exc:
        assert exc.problems


_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers(min_value=-10**40, max_value=10**40) | st.floats()
    | st.text(max_size=6) | st.sampled_from(_NUMBERS),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=4), inner, max_size=3),
    max_leaves=6)


def _replace_somewhere(data: Any, draw: Any) -> None:
    """Replace one value at a random place in ``data`` (a dict) by a random value."""
    obj, parent, key = data, None, None
    while isinstance(obj, (dict, list)) and obj and draw(st.booleans()):
        keys = list(obj) if isinstance(obj, dict) else list(range(len(obj)))
        parent, key = obj, draw(st.sampled_from(keys))
        obj = obj[key]
    if parent is not None:
        parent[key] = draw(_VALUES)
    else:
        data[draw(st.text(max_size=8))] = draw(_VALUES)


@_settings
@given(st.sampled_from(range(len(_JSON))), st.data())
def test_the_json_reader_answers_every_document_with_a_scene_or_a_scene_error(
        which: int, data: st.DataObject) -> None:
    doc = json.loads(json.dumps(_JSON[which]))
    for _ in range(data.draw(st.integers(1, 4))):
        _replace_somewhere(doc, data.draw)
    text = json.dumps(doc)
    if data.draw(st.booleans()):  # and broken as text
        i = data.draw(st.integers(0, len(text)))
        text = text[:i] + data.draw(st.sampled_from(["[" * 5000, "{", "}", '"', ",", "NaN", "-"])) + text[i:]
    try:
        parse_scene_json(text, "fuzz.json")
    except SceneError as exc:
        assert exc.problems and all(p.message for p in exc.problems)
