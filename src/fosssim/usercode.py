"""A user's module in a catalogue: loading it, checking what its plug-ins return, and
telling its failures at its own lines.

This is what runs inside the sandbox's worker (and in ``fosssim run --code
--no-sandbox``); nothing here is a protection. :func:`load_user_code` runs the
module into a fresh catalogue over the built-ins and wraps each force and
integrator the module defines, so that a wrong shape or a NaN is reported with
the plug-in's name and what was expected instead of failing somewhere deep in
the integrator. :func:`problem_of` turns any exception into the page's
``CodeProblem`` fields, with the traceback cut to the user's frames.
"""

from __future__ import annotations

import traceback
from collections.abc import Callable
from pathlib import Path
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from fosssim.catalogue import Catalogue, FloatArray, IntegratorFn
from fosssim.forces.base import Force
from fosssim.forces.per_instance import ForceResultError, InstanceForce
from fosssim.sparse import Triplets

if TYPE_CHECKING:
    from fosssim.system import System

__all__ = ["UserCode", "UserCodeError", "load_user_code", "problem_of", "STUB_PATH", "stub"]

STUB_PATH = Path(__file__).resolve().parent / "examples" / "stub.py"


def stub() -> str:
    """The module the code editor starts with: a force and an integrator, explained."""
    return STUB_PATH.read_text(encoding="utf-8")


_BASE_DESCRIBE = Force.__dict__["describe"].__func__


class UserCodeError(Exception):
    """A plug-in broke its contract (a shape, a NaN); the message names it and what was expected.

    ``line``: where the plug-in's method is defined in the user's module (the error is
    found after the method returned, so no frame of the user's is left to point at it).
    """

    def __init__(self, message: str, line: int | None = None):
        super().__init__(message)
        self.line = line


def _line_of(fn: Any) -> int | None:
    """The first line of a function's definition (a decorator's line, if decorated)."""
    code = getattr(getattr(fn, "__func__", fn), "__code__", None)
    return code.co_firstlineno if code is not None else None


@dataclass
class UserCode:
    """A loaded module: the catalogue it made and what it added or replaced."""

    catalogue: Catalogue
    filename: str
    forces: list[str] = field(default_factory=list)
    integrators: list[str] = field(default_factory=list)
    replaced: list[str] = field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        return {
            # Force's own describe(), from the declarations checked at registration: a class
            # may override describe() with anything.
            "forces": [_BASE_DESCRIBE(self.catalogue.forces[n]) for n in self.forces],
            "integrators": self.integrators,
            "replaced": self.replaced,
            "all_integrators": self.catalogue.integrator_names(),
        }


def load_user_code(source: str, filename: str = "user.py") -> UserCode:
    """Run ``source`` into a new catalogue over the built-ins; its exceptions propagate."""
    base = Catalogue.builtin()
    mine = Catalogue()
    mine.load_module(source, filename)
    out = UserCode(base.overlay(mine), filename)
    for name, cls in mine.forces.items():
        # An InstanceForce checks each instance's results itself (ForceResultError).
        out.catalogue.forces[name] = cls if issubclass(cls, InstanceForce) else checked_force(cls)
        out.forces.append(name)
    for name, fn in mine.integrators.items():
        out.catalogue.integrators[name] = checked_integrator(name, fn)
        out.integrators.append(name)
    out.replaced = sorted(n for n in [*mine.forces, *mine.integrators]
                          if n in base.forces or n in base.integrators)
    return out


# --- contracts of plug-ins ---------------------------------------------------------------


def _not_finite(a: FloatArray) -> str:
    bad = np.flatnonzero(~np.isfinite(a))
    shown = ", ".join(str(int(k)) for k in bad[:5]) + (", ..." if bad.size > 5 else "")
    return f"{bad.size} entries are NaN or infinite (at {shown})"


def checked_force(cls: type[Force]) -> type[Force]:
    """A subclass of the user's force whose results are checked after every call."""
    what = f"force <{cls.xml_name}> ({cls.__name__})"
    lines = {name: _line_of(getattr(cls, name, None))
             for name in ("energy", "add_gradient", "add_hess_x", "add_hess_v")}

    class Checked(cls):  # type: ignore[valid-type, misc]
        def energy(self, x: FloatArray, v: FloatArray) -> float:
            e = super().energy(x, v)
            try:
                value = float(e)
            except (TypeError, ValueError):
                raise UserCodeError(f"{what}: energy returned {type(e).__name__} {e!r}; "
                                    "expected a number", lines["energy"]) from None
            if not np.isfinite(value):
                raise UserCodeError(f"{what}: energy returned {value}; expected a finite number",
                                    lines["energy"])
            return value

        def add_gradient(self, x: FloatArray, v: FloatArray, grad: FloatArray) -> None:
            super().add_gradient(x, v, grad)
            if grad.shape != x.shape:
                raise UserCodeError(f"{what}: add_gradient changed the gradient's shape to "
                                    f"{grad.shape}; expected {x.shape}", lines["add_gradient"])
            if not np.isfinite(grad).all():
                raise UserCodeError(f"{what}: after add_gradient {_not_finite(grad)} of the "
                                    f"gradient (shape {x.shape}, 2 entries per particle)",
                                    lines["add_gradient"])

        def add_hess_x(self, x: FloatArray, v: FloatArray, H: Triplets) -> None:
            start = len(H.vals)
            super().add_hess_x(x, v, H)
            _check_triplets(f"{what}: add_hess_x", H, start, x.size, lines["add_hess_x"])

        def add_hess_v(self, x: FloatArray, v: FloatArray, H: Triplets) -> None:
            start = len(H.vals)
            super().add_hess_v(x, v, H)
            _check_triplets(f"{what}: add_hess_v", H, start, x.size, lines["add_hess_v"])

    Checked.__name__ = cls.__name__
    Checked.__qualname__ = cls.__qualname__
    Checked.__doc__ = cls.__doc__
    return Checked


def _check_triplets(what: str, H: Triplets, start: int, n: int, line: int | None) -> None:
    for rows, cols, vals in zip(H.rows[start:], H.cols[start:], H.vals[start:]):
        r, c = np.asarray(rows), np.asarray(cols)
        if not (r.shape == c.shape and r.size == vals.size):
            raise UserCodeError(f"{what}: rows, cols and values of one H.add must have as many "
                                f"entries each; got {r.size}, {c.size} and {vals.size}", line)
        if r.size and (r.min() < 0 or c.min() < 0 or r.max() >= n or c.max() >= n):
            raise UserCodeError(f"{what}: an entry's row or column is outside 0..{n - 1} "
                                f"(2 per particle)", line)
        if not np.isfinite(vals).all():
            raise UserCodeError(f"{what}: {_not_finite(vals)} of the values added", line)


def checked_integrator(name: str, fn: IntegratorFn) -> IntegratorFn:
    """The user's integrator, its result checked: two finite arrays of the state's shape."""
    what = f"integrator '{name}' ({getattr(fn, '__name__', 'function')})"
    line = _line_of(fn)

    def step(system: System, x: FloatArray, v: FloatArray, dt: float) -> tuple[FloatArray, FloatArray]:
        out = fn(system, x, v, dt)
        if not (isinstance(out, tuple) and len(out) == 2):
            raise UserCodeError(f"{what} returned {type(out).__name__}; expected a pair "
                                "(x_new, v_new)", line)
        res = []
        for label, a in zip(("x_new", "v_new"), out):
            arr = np.asarray(a, dtype=np.float64) if _numeric(a) else None
            if arr is None:
                raise UserCodeError(f"{what} returned {label} of type {type(a).__name__}; "
                                    f"expected a float array of shape {x.shape}", line)
            if arr.shape != x.shape:
                raise UserCodeError(f"{what} returned {label} of shape {arr.shape}; expected "
                                    f"{x.shape} (2 entries per particle, {system.n} particles)",
                                    line)
            if not np.isfinite(arr).all():
                raise UserCodeError(f"{what} returned {label} in which {_not_finite(arr)}", line)
            res.append(arr)
        return res[0], res[1]

    step.__name__ = getattr(fn, "__name__", "step")
    step.__wrapped__ = fn  # type: ignore[attr-defined]
    return step


def _numeric(a: Any) -> bool:
    try:
        return np.asarray(a).dtype.kind in "fiub"
    except Exception:  # noqa: BLE001 - anything numpy cannot read is not numeric
        return False


# --- failures told at the user's lines ----------------------------------------------------


def problem_of(exc: BaseException, filename: str, during: str,
               frames_filter: Callable[[str], bool] | None = None) -> dict[str, Any]:
    """``CodeProblem`` fields for ``exc``: message, line, column, the user's frames only."""
    is_user = frames_filter or (lambda f: f == filename)
    if isinstance(exc, SyntaxError) and is_user(exc.filename or ""):
        text = (exc.text or "").rstrip("\n")
        return {"message": f"{type(exc).__name__}: {exc.msg}", "line": exc.lineno,
                "column": exc.offset, "traceback": [
                    {"line": exc.lineno or 0, "function": "<module>", "text": text.strip()}],
                "limit": None, "during": during}
    entries = [{"line": fs.lineno or 0, "function": fs.name,
                "text": (fs.line or "").strip()[:_TEXT_CHARS]}
               for fs in traceback.extract_tb(exc.__traceback__) if is_user(fs.filename)]
    # A recursion leaves ~1000 frames of the same few lines: the outermost and innermost
    # are what tell it (and the answer must stay small: it crosses the sandbox's pipe).
    if len(entries) > _FRAMES:
        entries = entries[:_FRAMES // 4] + entries[-(_FRAMES - _FRAMES // 4):]
    message = "".join(traceback.format_exception_only(type(exc), exc)).strip()
    if len(message) > _MESSAGE_CHARS:
        message = message[:_MESSAGE_CHARS] + " [...]"
    # A broken contract is the plug-in's, found after it returned: its definition is the
    # place to look, not the line that called it (an integrator's system.force, say).
    line = _contract_line(exc, is_user)
    if line is None and entries:
        line = entries[-1]["line"]
    if isinstance(exc, MemoryError):
        return {"message": "memory: the code asked for more memory than the sandbox allows"
                + (f" ({message})" if str(exc) else ""), "line": line, "column": None,
                "traceback": entries, "limit": "memory", "during": during}
    if isinstance(exc, UserCodeError) or getattr(exc, "fosssim_limit", None):
        message = str(exc)  # says what happened in its own words, without the class name
    if isinstance(exc, SystemExit):
        message = (f"SystemExit: the code called sys.exit({exc.code!r}) or raised SystemExit; "
                   "the simulation went on without it")
    limit = _limit_of(exc)
    return {"message": message, "line": line, "column": None, "traceback": entries,
            "limit": limit, "during": during}


_FRAMES = 40
_TEXT_CHARS = 300
_MESSAGE_CHARS = 4000


def _contract_line(exc: BaseException, is_user: Callable[[str], bool]) -> int | None:
    """Where the plug-in that broke its contract is defined (its frame is gone by then)."""
    if isinstance(exc, UserCodeError):
        return exc.line
    if isinstance(exc, ForceResultError):
        # Raised by InstanceForce after the user's method returned: the force is the
        # ``self`` of a frame of the traceback, its method the one the error names.
        tb = exc.__traceback__
        while tb is not None:
            obj = tb.tb_frame.f_locals.get("self")
            if isinstance(obj, InstanceForce):
                cls = type(obj)
                fn = cls._instance_energy if exc.method == "energy" else getattr(cls, exc.method,
                                                                                  None)
                code = getattr(fn, "__code__", None)
                if code is not None and is_user(code.co_filename):
                    return int(code.co_firstlineno)
            tb = tb.tb_next
    return None


def _limit_of(exc: BaseException) -> str | None:
    """The sandbox limit an OSError stands for, if any (the audit hook's errors say it too)."""
    limit = getattr(exc, "fosssim_limit", None)
    if limit is not None:
        return str(limit)
    import errno
    if isinstance(exc, OSError):
        return {errno.EFBIG: "file size", errno.ENOSPC: "file size", errno.EDQUOT: "file size",
                errno.ENOMEM: "memory", errno.EMFILE: "files"}.get(exc.errno or 0)
    return None
