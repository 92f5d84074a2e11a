"""The message schema: the frame layout, message parsing, and the generated TypeScript."""

from __future__ import annotations

import struct

import pytest
from pydantic import TypeAdapter, ValidationError

from fosssim.server import protocol
from fosssim.server.typescript import TS_PATH, render

CLIENT = TypeAdapter(protocol.ClientMessage)


def test_checked_in_typescript_is_current() -> None:
    assert TS_PATH.exists(), f"{TS_PATH} is missing: run python scripts/gen_protocol.py"
    assert TS_PATH.read_text(encoding="utf-8") == render(), \
        "web/src/protocol.ts is out of date: run python scripts/gen_protocol.py"


def test_typescript_names_every_message_and_constant() -> None:
    ts = render()
    for model in protocol.SCHEMA_MODELS:
        assert f"export interface {model.__name__} " in ts
    assert "export interface Scene " in ts
    assert 'type: "load";' in ts and "scene: Scene;" in ts
    assert "export const FRAME_HEADER_BYTES = 48;" in ts
    assert "edges: [number, number][];" in ts


def test_frame_header_layout() -> None:
    head = protocol.pack_frame_header(7, 0.25, 1.5, -2.0, 3.0, 4.0)
    assert len(head) == protocol.FRAME_HEADER_BYTES == 48
    o = protocol.FRAME_OFFSETS
    assert struct.unpack_from("<I", head, o["kind"])[0] == protocol.FRAME_KIND_POSITIONS
    assert struct.unpack_from("<I", head, o["step"])[0] == 7
    for name, value in (("t", 0.25), ("kinetic", 1.5), ("potential", -2.0),
                        ("momentum_x", 3.0), ("momentum_y", 4.0)):
        assert struct.unpack_from("<d", head, o[name])[0] == value


def test_client_messages_are_read_by_type() -> None:
    assert isinstance(CLIENT.validate_python({"type": "play"}), protocol.PlayMessage)
    step = CLIENT.validate_python({"type": "step"})
    assert isinstance(step, protocol.StepMessage) and step.count == 1
    assert CLIENT.validate_python({"type": "speed", "steps_per_frame": 10}).steps_per_frame == 10


@pytest.mark.parametrize("bad", [
    {"type": "warp"},
    {"type": "speed", "steps_per_frame": 0},
    {"type": "speed", "steps_per_frame": protocol.STEPS_PER_FRAME_MAX + 1},
    {"type": "rate", "fps": 0},
    {"type": "step", "count": -1},
    {"type": "play", "extra": 1},
])
def test_bad_client_messages_are_refused(bad: dict) -> None:
    with pytest.raises(ValidationError):
        CLIENT.validate_python(bad)
