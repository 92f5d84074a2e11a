"""What every kind's XML reader does the same way, around the kind's own elements.

A kind's reader (``fosssim.kinds.<kind>.xml``) names its elements and reads
each one; this module holds the parts that are the same for every kind: which
kind a document or file is (its first ``<simtype type=...>``), the reader's
lifetime (its warnings said once at the end), a 0/1 switch attribute, the
required elements, and turning the scene's rule problems into located ones
(file and line) while leaving out those about values that could not be read.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, TypeVar

from fosssim.scene import Problem, SceneError

if TYPE_CHECKING:
    from fosssim.io.xml import Element, Warn, _Reader

__all__ = ["is_kind_document", "is_kind_file", "read_with_reader", "read_switch",
           "require_elements", "raise_located"]

T = TypeVar("T")


def is_kind_document(children: list[Element], simtype: str) -> bool:
    """Whether the first ``<simtype>`` among the root's children says ``simtype``."""
    for e in children:
        if e.name == "simtype":
            return e.attrs.get("type", "").strip() == simtype
    return False


def is_kind_file(path: str, simtype: str) -> bool:
    """Whether the scene file at ``path`` (XML, or JSON by its suffix) is of ``simtype``;
    False when it cannot be read (the real reader then says what is wrong)."""
    import json
    from pathlib import Path

    from fosssim.io.xml import _Tokens
    try:
        text = Path(path).read_text(encoding="utf-8", errors="replace")
        if Path(path).suffix.lower() == ".json":
            data = json.loads(text)
            return isinstance(data, dict) and data.get("simtype") == simtype
        return is_kind_document(_Tokens(text, path).elements()[1], simtype)
    except Exception:  # noqa: BLE001 - the real reader reports what is wrong
        return False


def read_with_reader(file: str, warn: Warn | None, read: Callable[[_Reader], T]) -> T:
    """``read(reader)`` with a fresh attribute reader of the particle format's tokenizer;
    its warnings (collected to say each kind once) are passed to ``warn`` at the end,
    whether reading succeeded or not."""
    from fosssim.catalogue import Catalogue
    from fosssim.io.xml import _Reader

    r = _Reader(file, warn, Catalogue.builtin())
    try:
        return read(r)
    finally:
        r.warnings.flush()


def read_switch(r: _Reader, e: Element, index: int | None, name: str, default: bool) -> bool:
    """A 0/1 attribute: only "0" and "1" are read; absent or wrong gives ``default``
    (a wrong one is also a problem of the element)."""
    raw = e.attrs.get(name)
    if raw is None:
        return default
    s = raw.strip()
    if s not in ("0", "1"):
        r.problem(e, index, name, f"expected 0 or 1, got '{raw}'")
        return default
    return s == "1"


def require_elements(r: _Reader, root: Element, seen: set[str], required: Iterable[str],
                     file: str) -> None:
    """A problem at the root's line for every required element the document lacks."""
    for what in required:
        if what not in seen:
            r.problems.append(Problem(what, None, None, f"the scene has no <{what}> element",
                                      line=root.line, file=file))


def raise_located(r: _Reader, rules: list[Problem], file: str,
                  line_of: Callable[[Element, Problem, int | None], int | None] | None = None
                  ) -> None:
    """SceneError with the reader's problems and the scene's ``rules`` located (file and
    line of the element, or of its attribute); nothing when there are none.

    A rule about a value that could not be read (it stands in as NaN or -1) would only
    repeat what was said, so it is left out. ``line_of(element, problem, line)`` may
    refine the line (an attribute given several times).
    """
    unread = {(p.kind, p.index, p.attribute) for p in r.problems}
    located = []
    for p in rules:
        if (p.kind, p.index, p.attribute) in unread:
            continue
        e = r.where.get((p.kind, p.index))
        line = e.attr_lines.get(p.attribute or "", e.line) if e is not None else None
        if e is not None and line_of is not None:
            line = line_of(e, p, line)
        located.append(Problem(p.kind, p.index, p.attribute, p.message, line=line, file=file))
    if r.problems or located:
        raise SceneError(r.problems + located)
