"""The JSON form: lossless with the model, and clear errors."""

from __future__ import annotations

import json

import pytest

from fosssim.demos import DEMOS
from fosssim.io.json import parse_scene_json, scene_from_dict, scene_to_dict, scene_to_json
from fosssim.scene import SceneError


@pytest.mark.parametrize("name", list(DEMOS))
def test_round_trip(name: str) -> None:
    s = DEMOS[name]()
    assert parse_scene_json(scene_to_json(s)) == s
    assert scene_from_dict(json.loads(json.dumps(scene_to_dict(s)))) == s


def test_type_errors_name_the_field() -> None:
    d = scene_to_dict(DEMOS["spring"]())
    d["particles"][1]["m"] = "heavy"
    with pytest.raises(SceneError) as info:
        scene_from_dict(d, "s.json")
    p = info.value.problems[0]
    assert (p.kind, p.index, p.attribute, p.file) == ("particle", 1, "m", "s.json")


def test_rule_errors_name_the_field() -> None:
    d = scene_to_dict(DEMOS["spring"]())
    d["forces"][0]["edge"] = 5
    with pytest.raises(SceneError) as info:
        scene_from_dict(d)
    p = info.value.problems[0]
    assert (p.kind, p.index, p.attribute) == ("springforce", 0, "edge")
    assert "edge 5" in p.message


def test_malformed_json() -> None:
    with pytest.raises(SceneError, match="malformed JSON"):
        parse_scene_json('{"particles": [', "x.json")
    with pytest.raises(SceneError, match="JSON object"):
        parse_scene_json("[1, 2]")
