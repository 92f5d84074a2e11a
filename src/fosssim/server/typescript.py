"""Writing the protocol's TypeScript types from its pydantic models.

``web/src/protocol.ts`` is the output of :func:`render`; it is checked in and
a test compares it with a fresh rendering. The translation covers what the
protocol's JSON Schema uses: objects, arrays, tuples, unions, literals, nulls,
open objects (``additionalProperties``) and a ``tsType`` override.

Every property is required in TypeScript: pydantic writes every field of a
model (defaults included), so whatever the server sends has them all, and the
page sends whole objects too (the server would fill in left-out defaults).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from pydantic import BaseModel
from pydantic.json_schema import models_json_schema

from fosssim.server import protocol

__all__ = ["render", "TS_PATH", "main"]

TS_PATH = Path(__file__).resolve().parents[3] / "web" / "src" / "protocol.ts"

_HEADER = """\
// GENERATED from src/fosssim/server/protocol.py by scripts/gen_protocol.py. Do not edit:
// change the Python models and run `python scripts/gen_protocol.py`.
/* eslint-disable */
"""


def _name(ref: str) -> str:
    return ref.rsplit("/", 1)[-1]


def _type(s: dict[str, Any], indent: str) -> str:
    """The TypeScript type of schema ``s`` (nested objects indented by ``indent``)."""
    if "tsType" in s:
        return str(s["tsType"])
    if "$ref" in s:
        return _name(s["$ref"])
    if "const" in s:
        return json.dumps(s["const"])
    if "enum" in s:
        return " | ".join(json.dumps(v) for v in s["enum"])
    if "anyOf" in s or "oneOf" in s:
        parts: list[str] = []
        for sub in s.get("anyOf", s.get("oneOf", [])):
            t = _type(sub, indent)
            if t not in parts:
                parts.append(t)
        return " | ".join(parts)
    t = s.get("type")
    if t in ("number", "integer"):
        return "number"
    if t in ("string", "boolean", "null"):
        return str(t)
    if t == "array":
        if "prefixItems" in s:
            return "[" + ", ".join(_type(x, indent) for x in s["prefixItems"]) + "]"
        item = _type(s.get("items", {}), indent)
        return f"({item})[]" if "|" in item else f"{item}[]"
    if t == "object" or "properties" in s:
        return _object(s, indent)
    return "unknown"


def _doc(text: str | None, indent: str) -> str:
    if not text:
        return ""
    lines = [ln.rstrip() for ln in text.strip().splitlines()]
    if len(lines) == 1:
        return f"{indent}/** {lines[0]} */\n"
    return f"{indent}/**\n" + "".join(f"{indent} * {ln}".rstrip() + "\n" for ln in lines) \
        + f"{indent} */\n"


def _object(s: dict[str, Any], indent: str) -> str:
    props: dict[str, Any] = s.get("properties", {})
    extra = s.get("additionalProperties", False if props else True)
    inner = indent + "  "
    body = ""
    for key, sub in props.items():
        body += _doc(sub.get("description"), inner)
        body += f"{inner}{key}: {_type(sub, inner)};\n"
    if extra is True or extra == {}:
        body += f"{inner}[key: string]: unknown;\n"
    elif isinstance(extra, dict):
        body += f"{inner}[key: string]: {_type(extra, inner)};\n"
    if not body:
        return "Record<string, never>"
    return "{\n" + body + indent + "}"


def _constant(name: str, value: Any) -> str:
    if isinstance(value, dict):
        fields = "".join(f"  {k}: {json.dumps(v)},\n" for k, v in value.items())
        return f"export const {name} = {{\n{fields}}} as const;\n"
    return f"export const {name} = {json.dumps(value)};\n"


def render() -> str:
    """The whole of ``web/src/protocol.ts``."""
    models: list[type[BaseModel]] = protocol.SCHEMA_MODELS
    _, schema = models_json_schema([(m, "serialization") for m in models],
                                   ref_template="#/$defs/{model}")
    defs: dict[str, Any] = schema["$defs"]
    out = [_HEADER]
    out.append("\n// ---- binary frame layout and limits\n\n")
    out.extend(_constant(k, v) for k, v in protocol.SCHEMA_CONSTANTS.items())
    out.append("\n// ---- models\n")
    for name in sorted(defs, key=lambda n: (n not in {m.__name__ for m in models}, n)):
        d = defs[name]
        out.append("\n" + _doc(d.get("description"), ""))
        if d.get("type") == "object" or "properties" in d:
            out.append(f"export interface {name} {_object(d, '')}\n")
        else:
            out.append(f"export type {name} = {_type(d, '')};\n")
    out.append("\n// ---- unions by \"type\"\n\n")
    for uname, members in protocol.SCHEMA_UNIONS.items():
        out.append(f"export type {uname} =\n" + "".join(f"  | {m.__name__}\n" for m in members)
                   + ";\n")
    return "".join(out).replace("\n\n\n", "\n\n")


def main(argv: list[str] | None = None) -> int:
    """``--check``: exit 1 if the file differs; otherwise (re)write it."""
    argv = sys.argv[1:] if argv is None else argv
    text = render()
    if "--check" in argv:
        current = TS_PATH.read_text(encoding="utf-8") if TS_PATH.exists() else ""
        if current != text:
            print(f"{TS_PATH} is out of date: run python scripts/gen_protocol.py", file=sys.stderr)
            return 1
        return 0
    TS_PATH.parent.mkdir(parents=True, exist_ok=True)
    TS_PATH.write_text(text, encoding="utf-8")
    print(f"wrote {TS_PATH}")
    return 0
