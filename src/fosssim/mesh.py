"""Meshing helpers: elastic bodies as ready-to-run scenes.

Each function returns a validated :class:`~fosssim.scene.Scene`:

- :func:`rectangle`, :func:`disc`, :func:`polygon`: a triangulated sheet, one
  ``elasticbodycstforce`` per triangle (Delaunay triangulation by
  ``scipy.spatial.Delaunay``), with lumped masses (each triangle gives a third of
  its mass to each vertex).
- :func:`rod`: a polyline of particles with ``elasticbodyspringforce`` along its
  segments and ``elasticbodybendingforce`` at its interior vertices.

Lengths are in scene units, masses per area (sheets) or per length (rods).
Particles to hold still are chosen with ``fixed``: a side of the body's
bounding box (``"left"``, ``"right"``, ``"top"``, ``"bottom"``), a list of sides,
particle indices, or a function of the positions (N, 2) returning a mask (N,).
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Literal, Union

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import Delaunay

from fosssim.scene import (Edge, ForceSpec, Integrator, Particle, Problem, Scene, SceneError,
                           Viewport, validate)

__all__ = ["Material", "Setup", "rectangle", "disc", "polygon", "rod", "SIDES",
           "MAX_PARTICLES", "MAX_VERTICES", "Cancelled", "cancel_when"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
Fixed = Union[None, str, Sequence[str], Sequence[int], Callable[[FloatArray], NDArray[np.bool_]]]
EdgeMode = Literal["boundary", "all", "none"]

SIDES = ("left", "right", "top", "bottom")
# Triangles with less than this fraction of the mean triangle area are slivers
# of the triangulation (e.g. along a straight boundary) and are dropped.
SLIVER = 1e-9
# The largest body made unless the caller asks for more (``max_particles``): about 0.5 GB
# and 10 s of work at its peak (a 200 x 200-cell sheet has 40,401 particles). Every size is
# estimated before anything is allocated, so a request for a billion particles is refused
# at once instead of exhausting the machine.
MAX_PARTICLES = 50_000
# Polygons are checked for crossing edges pair by pair: O(K^2) memory in the corners.
MAX_VERTICES = 1_000
# Points tested against a polygon per block: bounds the (points x edges) arrays.
_BLOCK = 1 << 20


class Cancelled(Exception):
    """The meshing was stopped from another thread (its client went away)."""


_cancel = threading.local()


@contextmanager
def cancel_when(event: threading.Event) -> Iterator[None]:
    """Meshing in this thread raises :class:`Cancelled` soon after ``event`` is set."""
    previous = getattr(_cancel, "event", None)
    _cancel.event = event
    try:
        yield
    finally:
        _cancel.event = previous


def _checkpoint() -> None:
    event = getattr(_cancel, "event", None)
    if event is not None and event.is_set():
        raise Cancelled("meshing cancelled")


def _whole(value: float) -> bool:
    """Whether ``value`` is a whole number >= 1 (inf and NaN are not)."""
    return isinstance(value, (int, float)) and math.isfinite(value) and value >= 1 \
        and int(value) == value


def _check_size(attribute: str, count: float, max_particles: int | None) -> None:
    """Refuse, before any work, a body that would have more than the limit of particles."""
    limit = MAX_PARTICLES if max_particles is None else max_particles
    if not count <= limit:  # also NaN and inf
        shown = f"{count:,.0f}" if math.isfinite(count) else "infinitely many"
        raise _problem(attribute, f"would make {shown} particles; the limit is {limit:,}")


@dataclass(frozen=True)
class Material:
    """A sheet's material: Young's modulus E (energy per area), Poisson ratio nu, density per area."""

    youngsmodulus: float = 1000.0
    poissonratio: float = 0.3
    density: float = 1.0


@dataclass(frozen=True)
class Setup:
    """What turns a body into a scene: time stepping, gravity (an acceleration, down), duration."""

    integrator: str = "implicit-euler"
    dt: float = 0.01
    duration: float = 5.0
    gravity: float = 9.81


def _problem(attribute: str, message: str) -> SceneError:
    return SceneError(Problem("mesh", None, attribute, message))


# ---------------------------------------------------------------------------
# sheets


def rectangle(size: tuple[float, float] = (2.0, 1.0), cells: tuple[int, int] = (20, 10), *,
              center: tuple[float, float] = (0.0, 0.0), material: Material = Material(),
              setup: Setup = Setup(), fixed: Fixed = "left", edges: EdgeMode = "boundary",
              description: str | None = None, max_particles: int | None = None) -> Scene:
    """A ``size`` = (width, height) rectangle of ``cells`` = (nx, ny) cells, 2 nx ny triangles.

    Every shape refuses a body of more than ``max_particles`` (default
    :data:`MAX_PARTICLES`) particles before it starts.
    """
    (w, h), (nx, ny) = size, cells
    if not (w > 0 and h > 0 and math.isfinite(w) and math.isfinite(h)):
        raise _problem("size", f"width and height must be positive numbers, got {w} x {h}")
    if not (_whole(nx) and _whole(ny)):
        raise _problem("cells", f"cell counts must be whole numbers >= 1, got {nx} x {ny}")
    _check_size("cells", (int(nx) + 1) * (int(ny) + 1), max_particles)
    xs = center[0] + np.linspace(-w / 2, w / 2, int(nx) + 1)
    ys = center[1] + np.linspace(-h / 2, h / 2, int(ny) + 1)
    X, Y = np.meshgrid(xs, ys)
    points = np.column_stack([X.ravel(), Y.ravel()])
    text = description or (f"A {w:g} x {h:g} elastic sheet of {int(nx)} x {int(ny)} cells "
                           f"(E {material.youngsmodulus:g}, nu {material.poissonratio:g}).")
    return _sheet(points, _triangulate(points), material, setup, fixed, edges, text,
                  spacing=min(w / nx, h / ny))


def disc(radius: float = 1.0, rings: int = 8, *, center: tuple[float, float] = (0.0, 0.0),
         material: Material = Material(), setup: Setup = Setup(), fixed: Fixed = None,
         edges: EdgeMode = "boundary", description: str | None = None,
         max_particles: int | None = None) -> Scene:
    """A disc: a centre particle and ``rings`` concentric rings, ring k with 6k particles."""
    if not (radius > 0 and math.isfinite(radius)):
        raise _problem("radius", f"the radius must be a positive number, got {radius}")
    if not _whole(rings):
        raise _problem("rings", f"the number of rings must be a whole number >= 1, got {rings}")
    _check_size("rings", 1 + 3 * int(rings) * (int(rings) + 1), max_particles)
    parts = [np.zeros((1, 2))]
    for k in range(1, int(rings) + 1):
        a = (np.arange(6 * k) + 0.5 * (k % 2)) * (2 * math.pi / (6 * k))
        parts.append(radius * k / rings * np.column_stack([np.cos(a), np.sin(a)]))
    points = np.concatenate(parts) + np.asarray(center, dtype=np.float64)
    text = description or (f"An elastic disc of radius {radius:g} with {int(rings)} rings "
                           f"(E {material.youngsmodulus:g}, nu {material.poissonratio:g}).")
    return _sheet(points, _triangulate(points), material, setup, fixed, edges, text,
                  spacing=radius / rings)


def polygon(points: Sequence[tuple[float, float]], spacing: float, *,
            material: Material = Material(), setup: Setup = Setup(), fixed: Fixed = None,
            edges: EdgeMode = "boundary", description: str | None = None,
            max_particles: int | None = None) -> Scene:
    """The inside of a simple polygon (vertices in order, either direction), meshed at ``spacing``.

    The boundary is sampled at ``spacing`` and the inside filled with a triangular
    lattice of that spacing; triangles of the Delaunay triangulation whose centroid
    is outside the polygon (in its concave parts) are dropped.
    """
    P = np.asarray(points, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 2 or len(P) < 3 or not np.all(np.isfinite(P)):
        raise _problem("points", "a polygon needs at least 3 (x, y) vertices of finite numbers")
    if not (spacing > 0 and math.isfinite(spacing)):
        raise _problem("spacing", f"the spacing must be a positive number, got {spacing}")
    if len(P) > MAX_VERTICES:
        raise _problem("points", f"a polygon has at most {MAX_VERTICES:,} corners, got {len(P):,}")
    lo, hi = P.min(axis=0), P.max(axis=0)
    row = spacing * math.sqrt(3) / 2
    with np.errstate(over="ignore"):
        rows, cols = float(hi[1] - lo[1]) / row, float(hi[0] - lo[0]) / spacing
        sides = float(np.sum(np.linalg.norm(np.diff(np.vstack([P, P[:1]]), axis=0), axis=1)))
    # The lattice covers the bounding box: that many points are made before the inside is kept.
    _check_size("spacing", (rows + 2) * (cols + 3) + sides / spacing + len(P), max_particles)
    _check_simple(P)
    boundary = _sample_boundary(P, spacing)
    nrows, ncols = int(rows) + 1, int(cols) + 2
    j, i = np.meshgrid(np.arange(nrows + 1), np.arange(ncols + 1), indexing="ij")
    lattice = np.column_stack([(lo[0] + (i + 0.5 * (j % 2)) * spacing).ravel(),
                               (lo[1] + j * row).ravel()])
    keep = _inside(lattice, P) & (_distance_to_boundary(lattice, P) > 0.5 * spacing)
    all_points = np.concatenate([boundary, lattice[keep]])
    tris = _triangulate(all_points)
    centroids = all_points[tris].mean(axis=1)
    tris = tris[_inside(centroids, P)]
    text = description or (f"An elastic polygon of {len(P)} corners meshed at spacing "
                           f"{spacing:g} (E {material.youngsmodulus:g}, "
                           f"nu {material.poissonratio:g}).")
    return _sheet(all_points, tris, material, setup, fixed, edges, text, spacing=spacing)


def _triangulate(points: FloatArray) -> IntArray:
    """Delaunay triangles (T, 3), counterclockwise, without slivers."""
    tris = Delaunay(points).simplices.astype(np.int64)
    area = _signed_area(points, tris)
    tris = tris[np.abs(area) > SLIVER * np.abs(area).mean()]
    flip = _signed_area(points, tris) < 0
    tris[flip] = tris[flip][:, [0, 2, 1]]
    return tris


def _signed_area(points: FloatArray, tris: IntArray) -> FloatArray:
    a, b, c = points[tris[:, 0]], points[tris[:, 1]], points[tris[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def _sheet(points: FloatArray, tris: IntArray, material: Material, setup: Setup, fixed: Fixed,
           edges: EdgeMode, description: str, spacing: float) -> Scene:
    if len(tris) == 0:
        raise _problem("spacing", "the mesh has no triangles; use a smaller spacing")
    _check_material(material)
    # Keep only points that belong to a triangle, renumbered in order.
    used = np.unique(tris)
    renumber = np.full(len(points), -1, dtype=np.int64)
    renumber[used] = np.arange(len(used))
    points, tris = points[used], renumber[tris]
    area = _signed_area(points, tris)
    mass = np.bincount(tris.ravel(), weights=np.repeat(material.density * area / 3, 3),
                       minlength=len(points))
    pinned = _fixed_mask(points, fixed)
    radius = 0.15 * spacing
    particles = [Particle(m=float(m), px=float(x), py=float(y), fixed=bool(f), radius=radius)
                 for (x, y), m, f in _polled(zip(points.tolist(), mass, pinned))]
    forces = [ForceSpec(type="elasticbodycstforce", i1=int(a), i2=int(b), i3=int(c),
                        youngsmodulus=material.youngsmodulus,
                        poissonratio=material.poissonratio,
                        xb1x=points[a, 0], xb1y=points[a, 1], xb2x=points[b, 0],
                        xb2y=points[b, 1], xb3x=points[c, 0], xb3y=points[c, 1])
              for a, b, c in _polled(tris.tolist())]
    return _scene(points, particles, forces, _mesh_edges(tris, edges, 0.05 * spacing),
                  setup, description)


def _polled(items: Iterator | Sequence, every: int = 2048) -> Iterator:  # type: ignore[type-arg]
    """The items, with a cancellation checkpoint every ``every`` of them."""
    for k, item in enumerate(items):
        if k % every == 0:
            _checkpoint()
        yield item


def _mesh_edges(tris: IntArray, mode: EdgeMode, radius: float) -> list[Edge]:
    """The triangles' edges: all of them, those on the boundary (in one triangle only), or none."""
    if mode == "none":
        return []
    if mode not in ("all", "boundary"):
        raise _problem("edges", f"unknown edge mode '{mode}'; expected boundary, all or none")
    pairs = np.sort(tris[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    uniq, count = np.unique(pairs, axis=0, return_counts=True)
    if mode == "boundary":
        uniq = uniq[count == 1]
    return [Edge(i=int(i), j=int(j), radius=radius) for i, j in uniq.tolist()]


def _check_material(material: Material) -> None:
    if not (material.youngsmodulus >= 0 and math.isfinite(material.youngsmodulus)):
        raise _problem("youngsmodulus", f"must be a number >= 0, got {material.youngsmodulus}")
    if not -1 < material.poissonratio < 1:
        raise _problem("poissonratio", f"the Poisson ratio must be in (-1, 1), got "
                       f"{material.poissonratio}")
    if not (material.density > 0 and math.isfinite(material.density)):
        raise _problem("density", f"must be a positive number, got {material.density}")


# ---------------------------------------------------------------------------
# rods


def rod(points: Sequence[tuple[float, float]], *, stretch: float = 100.0, bend: float = 1.0,
        density: float = 1.0, segments: int | None = None, straight: bool = False,
        setup: Setup = Setup(), fixed: Fixed = None, radius: float | None = None,
        description: str | None = None, max_particles: int | None = None) -> Scene:
    """A rod along the polyline ``points``.

    ``stretch`` is the springs' alpha (W = alpha/(2 l0) (l - l0)^2), ``bend`` the
    hinges' alpha; ``density`` is mass per length. ``segments`` resamples the
    polyline into that many equal pieces (default: one particle per point). The
    rest shape is the given one (rest angles from the polyline) unless
    ``straight`` (rest angles 0).
    """
    if segments is not None and _whole(segments):
        _check_size("segments", int(segments) + 1, max_particles)
    _check_size("points", len(points), max_particles)
    P = np.asarray(points, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 2 or len(P) < 2 or not np.all(np.isfinite(P)):
        raise _problem("points", "a rod needs at least 2 (x, y) points of finite numbers")
    seg = np.linalg.norm(np.diff(P, axis=0), axis=1)
    if np.any(seg == 0):
        k = int(np.argmax(seg == 0))
        raise _problem("points", f"points {k} and {k + 1} are the same; a rod's segments need "
                       "a length")
    if segments is not None:
        if not _whole(segments):
            raise _problem("segments", f"must be a whole number >= 1, got {segments}")
        P = _resample(P, int(segments))
    for name, value in (("stretch", stretch), ("bend", bend)):
        if not (value >= 0 and math.isfinite(value)):
            raise _problem(name, f"must be a number >= 0, got {value}")
    if not (density > 0 and math.isfinite(density)):
        raise _problem("density", f"must be a positive number, got {density}")
    d = np.diff(P, axis=0)
    length = np.linalg.norm(d, axis=1)
    mass = np.zeros(len(P))
    mass[:-1] += 0.5 * density * length
    mass[1:] += 0.5 * density * length
    pinned = _fixed_mask(P, fixed)
    r = 0.2 * float(length.min()) if radius is None else radius
    particles = [Particle(m=float(m), px=float(x), py=float(y), fixed=bool(f), radius=r)
                 for (x, y), m, f in _polled(zip(P.tolist(), mass, pinned))]
    forces = [ForceSpec(type="elasticbodyspringforce", i1=k, i2=k + 1, alpha=stretch,
                        l0=float(length[k])) for k in _polled(range(len(d)))]
    cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
    dot = np.einsum("ki,ki->k", d[:-1], d[1:])
    theta0 = np.zeros(len(cross)) if straight else np.arctan2(cross, dot)
    forces += [ForceSpec(type="elasticbodybendingforce", i1=k, i2=k + 1, i3=k + 2, alpha=bend,
                         theta0=float(theta0[k])) for k in _polled(range(len(cross)))]
    edges = [Edge(i=k, j=k + 1, radius=0.5 * r) for k in range(len(d))]
    text = description or (f"An elastic rod of {len(d)} segments (stretch {stretch:g}, "
                           f"bend {bend:g}).")
    return _scene(P, particles, forces, edges, setup, text)


def _resample(P: FloatArray, segments: int) -> FloatArray:
    """``segments + 1`` points equally spaced by arc length along the polyline ``P``."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
    t = np.linspace(0.0, s[-1], segments + 1)
    return np.column_stack([np.interp(t, s, P[:, 0]), np.interp(t, s, P[:, 1])])


# ---------------------------------------------------------------------------
# shared


def _fixed_mask(points: FloatArray, fixed: Fixed) -> NDArray[np.bool_]:
    """Which particles are fixed, from a side name, side names, indices or a function."""
    n = len(points)
    if fixed is None:
        return np.zeros(n, dtype=bool)
    if callable(fixed):
        mask = np.asarray(fixed(points), dtype=bool)
        if mask.shape != (n,):
            raise _problem("fixed", f"the function must return a mask of shape ({n},), "
                           f"got {mask.shape}")
        return mask
    items = [fixed] if isinstance(fixed, str) else list(fixed)
    mask = np.zeros(n, dtype=bool)
    lo, hi = points.min(axis=0), points.max(axis=0)
    tol = 1e-9 * max(float(np.max(hi - lo)), 1.0)
    for item in items:
        if isinstance(item, str):
            if item == "left":
                mask |= points[:, 0] <= lo[0] + tol
            elif item == "right":
                mask |= points[:, 0] >= hi[0] - tol
            elif item == "bottom":
                mask |= points[:, 1] <= lo[1] + tol
            elif item == "top":
                mask |= points[:, 1] >= hi[1] - tol
            else:
                raise _problem("fixed", f"unknown side '{item}'; expected one of "
                               + ", ".join(SIDES))
        else:
            if not (int(item) == item and 0 <= int(item) < n):
                raise _problem("fixed", f"particle {item} does not exist (0..{n - 1})")
            mask[int(item)] = True
    return mask


def _scene(points: FloatArray, particles: list[Particle], forces: list[ForceSpec],
           edges: list[Edge], setup: Setup, description: str) -> Scene:
    if setup.gravity != 0:
        forces = forces + [ForceSpec(type="simplegravity", fx=0.0, fy=-float(setup.gravity))]
    lo, hi = points.min(axis=0), points.max(axis=0)
    mid = 0.5 * (lo + hi)
    extent = float(np.max(hi - lo))  # the viewport's size is half the side of the view
    scene = Scene(description=description, duration=setup.duration,
                  integrator=Integrator(type=setup.integrator, dt=setup.dt),
                  viewport=Viewport(cx=float(mid[0]), cy=float(mid[1]), size=0.75 * extent),
                  particles=particles, edges=edges, forces=forces)
    return validate(scene)


def _blocks(q: FloatArray, P: FloatArray,
            f: Callable[[FloatArray, FloatArray], NDArray]) -> NDArray:  # type: ignore[type-arg]
    """``f`` over blocks of ``q``: its (block x K) temporaries stay within about _BLOCK entries."""
    size = max(1, _BLOCK // max(len(P), 1))
    parts = []
    for start in range(0, len(q), size):
        _checkpoint()
        parts.append(f(q[start:start + size], P))
    return np.concatenate(parts) if parts else f(q, P)


def _inside(q: FloatArray, P: FloatArray) -> NDArray[np.bool_]:
    """Points ``q`` (M, 2) strictly inside polygon ``P`` (K, 2) by the even-odd rule."""
    return _blocks(q, P, _inside_block)


def _inside_block(q: FloatArray, P: FloatArray) -> NDArray[np.bool_]:
    a, b = P, np.roll(P, -1, axis=0)
    qx, qy = q[:, 0:1], q[:, 1:2]
    straddles = (a[:, 1] > qy) != (b[:, 1] > qy)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = a[:, 0] + (qy - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return np.count_nonzero(straddles & (qx < x_cross), axis=1) % 2 == 1


def _distance_to_boundary(q: FloatArray, P: FloatArray) -> FloatArray:
    """Distance from each point (M, 2) to the polygon's edges, (M,)."""
    return _blocks(q, P, _distance_block)


def _distance_block(q: FloatArray, P: FloatArray) -> FloatArray:
    a, b = P, np.roll(P, -1, axis=0)
    ab = b - a
    t = np.einsum("mkd,kd->mk", q[:, None, :] - a[None], ab) / np.einsum("kd,kd->k", ab, ab)
    closest = a[None] + np.clip(t, 0.0, 1.0)[:, :, None] * ab[None]
    return np.linalg.norm(q[:, None, :] - closest, axis=2).min(axis=1)


def _sample_boundary(P: FloatArray, spacing: float) -> FloatArray:
    """The polygon's edges sampled at about ``spacing`` (each corner once)."""
    parts = []
    for a, b in zip(P, np.roll(P, -1, axis=0)):
        n = max(1, math.ceil(float(np.linalg.norm(b - a)) / spacing))
        t = np.arange(n)[:, None] / n
        parts.append(a + t * (b - a))
    return np.concatenate(parts)


def _check_simple(P: FloatArray) -> None:
    """Raise if two of the polygon's edges cross (or touch), or it has no area."""
    a, b = P, np.roll(P, -1, axis=0)
    k = len(P)
    i, j = np.triu_indices(k, 2)
    keep = ~((i == 0) & (j == k - 1))  # the last edge meets the first
    i, j = i[keep], j[keep]

    def orient(p: FloatArray, q: FloatArray, r: FloatArray) -> FloatArray:
        return np.sign((q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1])
                       - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0]))

    o1, o2 = orient(a[i], b[i], a[j]), orient(a[i], b[i], b[j])
    o3, o4 = orient(a[j], b[j], a[i]), orient(a[j], b[j], b[i])
    cross = (o1 * o2 <= 0) & (o3 * o4 <= 0)
    # Collinear edges (all orientations 0) meet only where their extents overlap.
    collinear = (o1 == 0) & (o2 == 0) & (o3 == 0) & (o4 == 0)
    lo_i, hi_i = np.minimum(a[i], b[i]), np.maximum(a[i], b[i])
    lo_j, hi_j = np.minimum(a[j], b[j]), np.maximum(a[j], b[j])
    overlap = np.all(np.maximum(lo_i, lo_j) <= np.minimum(hi_i, hi_j), axis=1)
    cross &= ~collinear | overlap
    if np.any(cross):
        e = int(np.argmax(cross))
        raise _problem("points", f"the polygon's edges {int(i[e])} and {int(j[e])} cross; "
                       "expected a simple polygon (vertices in order around it)")
    x, y = P[:, 0], P[:, 1]
    if not abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))) > 0:
        raise _problem("points", "the polygon has zero area")
