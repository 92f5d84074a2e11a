"""The interface every force implements, over all its instances at once.

The course's interface, in Python names and conventions (spec, "Forces"):

- ``energy(x, v) -> float``: the potential energy U of all instances.
- ``add_gradient(x, v, grad)``: ``grad += dU/dx`` (the gradient of the energy,
  so the force is ``-grad``); ``grad`` has shape (2N,).
- ``add_hess_x(x, v, H)``: adds ``d2U/dx2 = -dF/dx`` as triplets to ``H``.
- ``add_hess_v(x, v, H)``: adds ``-dF/dv`` as triplets to ``H``.

``x`` and ``v`` are flat float64 arrays of length 2N (particle i at [2i, 2i+1]).
A subclass declares its XML element name and parameters (:class:`Param`); the
scene reader, validation, JSON form and the web app's forms are driven by
that declaration, so a force registered at run time is a first-class citizen.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Literal

import numpy as np
from numpy.typing import NDArray

from fosssim.kernels.buffers import Reusable
from fosssim.kernels.pairs import differences
from fosssim.scene import Problem, Scene
from fosssim.sparse import Triplets

if TYPE_CHECKING:
    from fosssim.system import System

__all__ = ["Param", "Force", "Instances", "FloatArray", "IntArray", "pair_geometry",
           "pair_blocks", "outer", "symmetric", "EYE2"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

ParamKind = Literal["float", "int", "particle", "edge", "bool"]
Rule = Literal["any", "positive", "nonnegative", "below_one"]
# A force's instances: one dict per instance (from a scene), or one array per parameter.
Instances = Sequence[Mapping[str, Any]] | Mapping[str, Any]


@dataclass(frozen=True)
class Param:
    """One attribute of a force element.

    ``default`` is None for a required attribute, a number, or a function of
    (the parameters read so far, the scene) for defaults that depend on the
    scene (e.g. rest positions taken from particle positions). Such a function
    returns None where it cannot tell (e.g. its particle index is out of range);
    the attribute then stays missing and the index's own problem is reported.
    """

    name: str
    kind: ParamKind = "float"
    default: float | int | Callable[[Mapping[str, Any], Scene], float | None] | None = None
    rule: Rule = "any"
    doc: str = ""

    @property
    def required(self) -> bool:
        return self.default is None

    def describe(self) -> dict[str, Any]:
        """A JSON-able description, for forms."""
        d = self.default
        return {
            "name": self.name,
            "kind": self.kind,
            "required": self.required,
            "default": d if isinstance(d, (int, float)) else None,
            "rule": self.rule,
            "doc": self.doc,
        }


_KINDS: tuple[str, ...] = ("float", "int", "particle", "edge", "bool")
_RULES: tuple[str, ...] = ("any", "positive", "nonnegative", "below_one")

_RULE_TEXT = {
    "positive": "must be > 0",
    "nonnegative": "must be >= 0",
    "below_one": "must be < 1",
}


def _rule_ok(rule: Rule, value: Any) -> Any:
    """Whether ``value`` meets ``rule``: a bool for a number, a bool array for an array
    (True for "any")."""
    if rule == "positive":
        return value > 0
    if rule == "nonnegative":
        return value >= 0
    if rule == "below_one":
        return value < 1
    return True


# Exact types a parameter's value may have without a closer look (bool for "bool" only:
# elsewhere check_params reads True as 1, which the one-by-one check words).
_PLAIN_TYPES = frozenset({int, float})
_PLAIN_BOOL_TYPES = frozenset({int, float, bool})
# Whole numbers up to this size are exact in float64.
_EXACT_INTS = 2.0 ** 53


def _float(value: int | float) -> float:
    """``float(value)``, infinite for an int past float64's range."""
    try:
        return float(value)
    except OverflowError:
        return math.inf if value > 0 else -math.inf


def _screened(cls: type[Force], instances: Sequence[Mapping[str, Any]],
              counts: Mapping[str, int]) -> bool:
    """Whether no instance can have a problem that ``Force.check_params`` reports (False:
    maybe one has; never True where one has). A column at a time, in numpy."""
    known = frozenset(p.name for p in cls.params)
    required = frozenset(p.name for p in cls.params if p.required)
    if not all(known >= d.keys() >= required for d in instances):
        return False  # an unknown or a missing attribute
    for p in cls.params:
        column = [d[p.name] for d in instances if p.name in d]
        if not column:
            continue
        plain = _PLAIN_BOOL_TYPES if p.kind == "bool" else _PLAIN_TYPES
        if not set(map(type, column)) <= plain:
            return False  # a bool, a string, a numpy number...: checked one by one
        try:
            a = np.array(column, dtype=np.float64)
        except OverflowError:  # an int past float64
            return False
        if not np.isfinite(a).all():
            return False
        if p.kind in ("particle", "edge", "int") and not (
                (np.abs(a) < _EXACT_INTS).all() and (a == np.floor(a)).all()):
            return False
        if p.kind in ("particle", "edge"):
            if not ((a >= 0).all() and (a < counts[p.kind]).all()):
                return False
        elif not np.all(_rule_ok(p.rule, a)):
            return False
    return True


def overrides(cls: type[Force], name: str) -> bool:
    """Whether ``cls`` has its own classmethod ``name`` (``check_params``,
    ``fill_defaults``...), not Force's: the fast paths then ask it."""
    return getattr(getattr(cls, name), "__func__", None) is not getattr(Force, name).__func__


class Force:
    """Base class: all instances of one force type, as arrays.

    Subclasses set ``xml_name``, ``params`` and ``order`` (the original applies
    forces in a fixed order by type: springs 0, simple gravity 1, gravitational 2,
    constant 3, drag 4, vortex 5, penalty 6) and implement the four methods.
    ``has_energy``/``has_hess_x``/``has_hess_v`` say which are meaningful.
    """

    xml_name: ClassVar[str] = ""
    params: ClassVar[tuple[Param, ...]] = ()
    order: ClassVar[int] = 100
    description: ClassVar[str] = ""
    has_energy: ClassVar[bool] = True
    has_hess_x: ClassVar[bool] = True
    has_hess_v: ClassVar[bool] = False

    def __init__(self, instances: Instances, system: System):
        """``instances``: the validated parameters of every instance, in file order: a
        sequence of dicts (from a scene), or a dict of equal-length arrays (columns,
        for building large systems without a Scene)."""
        if isinstance(instances, Mapping):
            self.count = len(next(iter(instances.values()))) if instances else 0
        else:
            self.count = len(instances)

    def reused(self, name: str, shape: tuple[int, ...]) -> FloatArray:
        """A float64 work array of this force's own for ``name`` (contents undefined): the
        last one again once nothing else holds it (``kernels.buffers.Reusable``), such as
        the local Hessians that an assembly has copied."""
        work: dict[str, Reusable] = self.__dict__.setdefault("_reused", {})
        return work.setdefault(name, Reusable()).get(shape)

    # --- the course's interface -------------------------------------------------
    def energy(self, x: FloatArray, v: FloatArray) -> float:
        return 0.0

    def add_gradient(self, x: FloatArray, v: FloatArray, grad: FloatArray) -> None:
        raise NotImplementedError

    def add_hess_x(self, x: FloatArray, v: FloatArray, H: Triplets) -> None:
        return None

    def add_hess_v(self, x: FloatArray, v: FloatArray, H: Triplets) -> None:
        return None

    # --- helpers for subclasses -------------------------------------------------
    @staticmethod
    def column(instances: Instances, name: str, dtype: Any = np.float64) -> NDArray[Any]:
        """One parameter of every instance as an array of shape (K,)."""
        if isinstance(instances, Mapping):
            return np.asarray(instances[name], dtype=dtype).reshape(-1)
        return np.array([inst[name] for inst in instances], dtype=dtype).reshape(-1)

    # --- declaration-driven checks ----------------------------------------------
    @classmethod
    def fill_defaults(cls, params: Mapping[str, Any], scene: Scene) -> dict[str, Any]:
        """``params`` with every missing optional attribute set to its default."""
        out = dict(params)
        for p in cls.params:
            if p.name not in out and p.default is not None:
                value = p.default(out, scene) if callable(p.default) else p.default
                if value is not None:  # None: not computable (e.g. a bad index, reported by checks)
                    out[p.name] = value
        return out

    @classmethod
    def check_params(cls, params: Mapping[str, Any], index: int,
                     counts: Mapping[str, int], scene: Scene) -> list[Problem]:
        """Problems with one instance's parameters (missing, non-numeric, out of range)."""
        out: list[Problem] = []
        kind = cls.xml_name
        known = {p.name for p in cls.params}
        for name in params:
            if name not in known:
                out.append(Problem(kind, index, name, "unknown attribute; expected "
                                   + ", ".join(sorted(known))))
        for p in cls.params:
            if p.name not in params:
                if p.required:
                    out.append(Problem(kind, index, p.name, "required attribute is missing"))
                continue
            value = params[p.name]
            if isinstance(value, bool) and p.kind != "bool":
                value = int(value)
            if not isinstance(value, (int, float)):
                out.append(Problem(kind, index, p.name, f"expected a number, got {value!r}"))
                continue
            if p.kind in ("particle", "edge", "int"):
                if (not (math.isfinite(value) and value == int(value)) if isinstance(value, float)
                        else _float(value) != value):  # an int past float64's exact ones too
                    out.append(Problem(kind, index, p.name, f"expected a whole number, got {value!r}"))
                    continue
            if p.kind in ("particle", "edge"):
                count = counts[p.kind]
                if not 0 <= int(value) < count:
                    rng = f" (0..{count - 1})" if count else ""
                    out.append(Problem(kind, index, p.name,
                                       f"names {p.kind} {int(value)}, but the scene has {count} "
                                       f"{p.kind}s{rng}"))
                continue
            if not math.isfinite(_float(value)):
                out.append(Problem(kind, index, p.name, f"must be a finite number, got {value!r}"))
            elif not _rule_ok(p.rule, float(value)):
                out.append(Problem(kind, index, p.name, f"{_RULE_TEXT[p.rule]}, got {value!r}"))
        if not out:
            out.extend(cls.check_instance(params, index, scene))
        return out

    @classmethod
    def check_all(cls, instances: Sequence[Mapping[str, Any]], first: int,
                  counts: Mapping[str, int], scene: Scene) -> list[Problem]:
        """:meth:`check_params` of each of ``instances`` (numbered from ``first``), the
        problems in order. A scene's forces are checked on every load (a 100,000-particle
        cloth has 200,000 springs): the parameters are screened a column at a time, and
        only where the screen finds a possible problem are the instances checked one by
        one, which words the problems. A class that words its own checks
        (``check_params`` overridden) is checked one by one."""
        # (each instance's own copy of its parameters, as a class's hooks always had)
        if overrides(cls, "check_params") or not _screened(cls, instances, counts):
            return [p for k, params in enumerate(instances)
                    for p in cls.check_params(dict(params), first + k, counts, scene)]
        if overrides(cls, "check_instance"):
            return [p for k, params in enumerate(instances)
                    for p in cls.check_instance(dict(params), first + k, scene)]
        return []

    @classmethod
    def check_instance(cls, params: Mapping[str, Any], index: int, scene: Scene) -> list[Problem]:
        """Rules across parameters (e.g. distinct particles); override where needed."""
        return []

    @classmethod
    def distinct_particles(cls, params: Mapping[str, Any], index: int,
                           names: Sequence[str]) -> list[Problem]:
        """A problem if two of the named particle parameters are the same particle."""
        seen: dict[int, str] = {}
        for name in names:
            value = int(params[name])
            if value in seen:
                return [Problem(cls.xml_name, index, name,
                                f"particle {value} is repeated ('{seen[value]}' names it too); "
                                "expected different particles")]
            seen[value] = name
        return []

    @classmethod
    def declaration_problems(cls) -> list[str]:
        """What is wrong with the class's declarations (xml_name, params), in words."""
        out: list[str] = []
        name = cls.xml_name
        if not isinstance(name, str) or not name:
            return [f"{cls.__name__} has no xml_name: set xml_name = \"...\", the element name "
                    "scene files use"]
        if not all(c.isalnum() or c in "-_." for c in name) or not name[0].isalpha():
            out.append(f"xml_name {name!r} is not an element name: use letters, digits, '-', '_'")
        if not isinstance(cls.params, tuple) or not all(isinstance(p, Param) for p in cls.params):
            return out + [f"{cls.__name__}.params must be a tuple of fosssim.Param(...), got "
                          f"{cls.params!r}"]
        seen: set[str] = set()
        for p in cls.params:
            if not isinstance(p.name, str) or not p.name.isidentifier():
                out.append(f"parameter {p.name!r} is not a name: use letters, digits and '_'")
            elif p.name == "type":
                out.append("a parameter cannot be called 'type': scenes use it for the force's name")
            elif p.name in seen:
                out.append(f"parameter {p.name!r} is declared twice")
            seen.add(str(p.name))
            if p.kind not in _KINDS:
                out.append(f"parameter {p.name!r}: kind {p.kind!r} is not one of "
                           + ", ".join(_KINDS))
            if p.rule not in _RULES:
                out.append(f"parameter {p.name!r}: rule {p.rule!r} is not one of "
                           + ", ".join(_RULES))
            d = p.default
            if not (d is None or callable(d) or (isinstance(d, (int, float))
                                                 and math.isfinite(float(d)))):
                out.append(f"parameter {p.name!r}: default {d!r} is not a finite number")
        return out

    @classmethod
    def describe(cls) -> dict[str, Any]:
        """A JSON-able description of the force type, for the scene builder's forms."""
        return {
            "type": cls.xml_name,
            "description": _text(cls.description) or _text(cls.__doc__).strip().split("\n")[0],
            "params": [p.describe() for p in cls.params],
            "has_energy": bool(cls.has_energy),
            "has_hess_x": bool(cls.has_hess_x),
            "has_hess_v": bool(cls.has_hess_v),
        }


def _text(s: object) -> str:
    """A declared text (users' classes may put anything there)."""
    return s if isinstance(s, str) else ""


def pair_geometry(x: FloatArray, i: IntArray, j: IntArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """For particle pairs (i, j): ``d = x_j - x_i`` (K, 2), ``l = |d|`` (K,), ``n = d / l`` (K, 2)."""
    d, l2 = differences(x, i, j)
    l = np.sqrt(l2)
    return d, l, d / l[:, None]


def pair_blocks(B: FloatArray) -> FloatArray:
    """Local 4x4 Hessians [[B, -B], [-B, B]] from 2x2 blocks B of shape (K, 2, 2)."""
    K = B.shape[0]
    out = np.empty((K, 4, 4))
    out[:, 0:2, 0:2] = B
    out[:, 2:4, 2:4] = B
    out[:, 0:2, 2:4] = -B
    out[:, 2:4, 0:2] = -B
    return out


def outer(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise outer products: (K, 2) x (K, 2) -> (K, 2, 2)."""
    return a[:, :, None] * b[:, None, :]


def symmetric(H: FloatArray) -> FloatArray:
    """Local Hessians (K, d, d) made exactly symmetric, (H + H^T) / 2.

    Analytic Hessians are symmetric only up to round-off as computed; the
    implicit integrators' LDL^T path needs the assembled matrix to equal its
    transpose bit for bit.
    """
    return 0.5 * (H + H.transpose(0, 2, 1))


EYE2 = np.eye(2)
