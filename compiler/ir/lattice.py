"""The particle lattices of `include/mdsl/geometry.hpp`, counted in Python.

mdslc knows, before any C++ runs, how many particles each generator call of the solver will make
and where they will lie: the counts are reported (generated header, `--emit ir`) and checked
against the limits of `quantities.check`, the extents are checked against the domain. Each
function here follows the C++ function of the same name; `tests/python/test_lattice.py` compares
them with the solver's own counts.

Counts are floats: a scene with absurd numbers gets `inf` or a huge count (which the limits
refuse), never an exception. Where two walls overlap, the solver merges particles closer than
dx/2 (`remove_near_duplicates`), so a sum of wall counts is an upper bound.
"""
from __future__ import annotations

import math
from typing import Sequence, Tuple

from . import ParticleSource

Vector = Tuple[float, ...]

#: Above this many lattice rows a ball is counted by its volume (relative error ~ 1/rows).
_EXACT_BALL_ROWS_2D = 20_000
_EXACT_BALL_ROWS_3D = 300
#: Up to this many wall layers each layer is counted as the C++ computes it (the same rounding
#: of extent/dx, which matters where it lands on a half); above it, in closed form.
_EXACT_LAYERS = 100_000


def lround(x: float) -> float:
    """C's lround: nearest whole number, halves away from zero (Python's round goes to even)."""
    if not math.isfinite(x):
        return x
    return math.copysign(math.floor(abs(x) + 0.5), x)


def _inclusive_count(extent_over_dx: float) -> float:
    """`detail::inclusive_count`: points of an end-inclusive lattice, both ends hit."""
    return max(1.0, lround(extent_over_dx)) + 1.0


def _ratio(a: float, b: float) -> float:
    try:
        return a / b
    except ZeroDivisionError:
        return math.inf


def fill_box(lo: Vector, hi: Vector, dx: float) -> float:
    n = 1.0
    for l, h in zip(lo, hi):
        n *= max(0.0, lround(_ratio(h - l, dx)))
    return n


def _ball_rows(radius: float, dx: float) -> float:
    return math.ceil(radius / dx) + 1.0 if math.isfinite(radius / dx) else math.inf


def _offsets_inside(t: float, rows: float) -> float:
    """How many k = 0..rows-1 have (k + 1/2) < t: cells on one side of the centre."""
    return min(rows, float(math.ceil(t - 0.5))) if t > 0.5 else 0.0


def _ball(center_dim: int, radius: float, dx: float, rows: float) -> float:
    """Points c + (i - m + 1/2) dx, i = 0..2m-1 per axis, with |p - c| < radius."""
    if radius <= 0:
        return 0.0
    r = _ratio(radius, dx)                     # radius in spacings
    if not math.isfinite(r):
        return math.inf
    unit = math.pi * r * r if center_dim == 2 else 4.0 / 3.0 * math.pi * r * r * r
    limit = _EXACT_BALL_ROWS_2D if center_dim == 2 else _EXACT_BALL_ROWS_3D
    if rows > limit:
        return unit                            # the volume: 1/rows relative error at most
    m = int(rows)
    r2 = r * r
    total = 0.0
    offsets = [k + 0.5 for k in range(m)]
    if center_dim == 2:
        for x in offsets:
            left = r2 - x * x
            total += 2 * _offsets_inside(math.sqrt(left), m) if left > 0 else 0.0
        return 2 * total
    for x in offsets:
        for y in offsets:
            left = r2 - x * x - y * y
            if left <= 0:
                break
            total += 2 * _offsets_inside(math.sqrt(left), m)
    return 4 * total


def fill_ball(center: Vector, radius: float, dx: float) -> float:
    return _ball(len(center), radius, dx, _ball_rows(radius, dx))


def wall_solid_ball(center: Vector, radius: float, dx: float, layers: float) -> float:
    rows = _ball_rows(radius, dx)
    outer = _ball(len(center), radius, dx, rows)
    inner = radius - layers * dx
    return outer - (_ball(len(center), inner, dx, rows) if inner > 0 else 0.0)


def _layered(extents: Sequence[float], dx: float, layers: float) -> float:
    """Points of all layers of a flat wall: layer k has prod_d inclusive_count(e_d + 2k dx) over
    its in-plane extents e_d, computed as `wall_segment`/`wall_flat_box` do."""
    if layers <= _EXACT_LAYERS:
        total = 0.0
        for k in range(int(layers)):
            grow = k * dx
            total += math.prod(_inclusive_count(_ratio(e + 2 * grow, dx)) for e in extents)
        return total
    return _layered_sum([lround(_ratio(e, dx)) for e in extents], layers)


def _layered_sum(in_plane: Sequence[float], layers: float) -> float:
    """Sum over k = 0..layers-1 of prod_d (max(1, a_d + 2k) + 1), a_d = lround(extent_d/dx):
    the points of layer k of a flat wall. In closed form, so that a billion layers cost nothing
    (off by a few points where e_d/dx lands on a half)."""
    l = layers
    s1 = l * (l - 1) / 2                      # sum of k
    s2 = (l - 1) * l * (2 * l - 1) / 6        # sum of k^2
    first = [a + 1.0 for a in in_plane]       # a_d + 1 + 2k, the k-th factor for a_d >= 1
    if len(first) == 1:
        total = l * first[0] + 2 * s1
    else:
        a, b = first
        total = l * a * b + 2 * (a + b) * s1 + 4 * s2
    # Layer 0 of an axis with a_d = 0 has 2 points (max(1, 0) + 1), not a_d + 1 = 1.
    exact0 = math.prod(max(1.0, x) + 1.0 for x in in_plane)
    return total - math.prod(first) + exact0


def wall_segment(a: Vector, b: Vector, dx: float, layers: float) -> float:
    return _layered([_norm(a, b)], dx, layers)


def _norm(a: Vector, b: Vector) -> float:
    """|b - a| as Eigen's norm() computes it: the square root of the sum of squares."""
    return math.sqrt(sum((q - p) * (q - p) for p, q in zip(a, b)))


def wall_flat_box(lo: Vector, hi: Vector, dx: float, layers: float) -> float:
    extents = [h - l for l, h in zip(lo, hi)]
    in_plane = [e for e in extents if e != 0.0]
    if len(in_plane) != len(extents) - 1:
        return 0.0                             # not a flat box; lower never makes one
    return _layered(in_plane, dx, layers)


def wall_flat_box_periodic(lo: Vector, hi: Vector, periodic: Sequence[bool], dx: float,
                           layers: float) -> float:
    """`wall_flat_box_periodic`: as `wall_flat_box`, but along a periodic axis each layer has
    lround(extent/dx) points (the fluid's columns) and is not widened."""
    extents = [h - l for l, h in zip(lo, hi)]
    axes = [d for d, e in enumerate(extents) if e != 0.0]
    if len(axes) != len(extents) - 1:
        return 0.0
    fixed = math.prod(max(0.0, lround(_ratio(extents[d], dx))) for d in axes if periodic[d])
    rest = [extents[d] for d in axes if not periodic[d]]
    if not rest:
        return fixed * layers
    return fixed * _layered(rest, dx, layers)


def wall_solid_box(lo: Vector, hi: Vector, dx: float, layers: float) -> float:
    n = [max(1.0, lround(_ratio(h - l, dx))) for l, h in zip(lo, hi)]
    return math.prod(n) - math.prod(max(0.0, k - 2 * layers) for k in n)


def count(source: ParticleSource, dx: float, layers: float) -> float:
    """Particles one generator call makes."""
    args = dict(source.args)
    g = source.generator
    if g == "fill_box":
        return fill_box(args["lo"], args["hi"], dx)
    if g == "fill_ball":
        return fill_ball(args["center"], args["radius"], dx)
    if g == "wall_segment":
        return wall_segment(args["a"], args["b"], dx, layers)
    if g == "wall_flat_box":
        return wall_flat_box(args["lo"], args["hi"], dx, layers)
    if g == "wall_flat_box_periodic":
        return wall_flat_box_periodic(args["lo"], args["hi"], args["periodic"], dx, layers)
    if g == "wall_solid_box":
        return wall_solid_box(args["lo"], args["hi"], dx, layers)
    if g == "wall_solid_ball":
        return wall_solid_ball(args["center"], args["radius"], dx, layers)
    if g == "points":                          # explicit positions (CppGenerator), one each
        return float(len(args["points"]))
    raise ValueError(f"no particle count for generator {g!r}")


def extent(source: ParticleSource, dx: float, layers: float) -> Tuple[Vector, Vector]:
    """Bounding box of the particles one generator call makes (flat walls: all their rows)."""
    args = dict(source.args)
    reach = (layers - 1) * dx
    g = source.generator
    if g == "wall_segment":
        a, b, away = args["a"], args["b"], args["away"]
        length = math.dist(a, b)
        t = tuple(_ratio(q - p, length) for p, q in zip(a, b))
        corners = [tuple(p + s * reach * u + reach * n for p, u, n in zip(end, t, away))
                   for end, s in ((a, -1), (b, 1))] + [a, b]
    elif g in ("wall_flat_box", "wall_flat_box_periodic"):
        lo, hi, away = args["lo"], args["hi"], args["away"]
        periodic = args.get("periodic", (False,) * len(lo))
        corners = [tuple(x + reach * n for x, n in zip(lo, away)), lo, hi,
                   tuple(x + reach * n for x, n in zip(hi, away))]
        grow = [0.0 if n != 0 or p else reach for n, p in zip(away, periodic)]
        corners += [tuple(x - g_ for x, g_ in zip(lo, grow)),
                    tuple(x + g_ for x, g_ in zip(hi, grow))]
    elif g == "points":
        pts = args["points"]
        corners = [tuple(min(p[d] for p in pts) for d in range(len(pts[0]))),
                   tuple(max(p[d] for p in pts) for d in range(len(pts[0])))]
    elif g in ("wall_solid_ball", "fill_ball"):
        c, r = args["center"], args["radius"]
        corners = [tuple(x - r for x in c), tuple(x + r for x in c)]
    else:
        corners = [args["lo"], args["hi"]]
    dim = len(corners[0])
    lo_out = [min(p[d] for p in corners) for d in range(dim)]
    hi_out = [max(p[d] for p in corners) for d in range(dim)]
    if g == "wall_flat_box_periodic":
        # Along a periodic axis: the fluid's columns, lo + (i + 1/2) dx, i < lround(extent/dx).
        for d, p in enumerate(args["periodic"]):
            if p:
                n = lround(_ratio(args["hi"][d] - args["lo"][d], dx))
                lo_out[d] = args["lo"][d] + 0.5 * dx
                hi_out[d] = args["lo"][d] + (n - 0.5) * dx
    return tuple(lo_out), tuple(hi_out)


def cells(lo: Vector, hi: Vector, cell_size: float) -> Tuple[float, ...]:
    """Cells per axis of `CellGrid(lo, hi, cell_size)`: floor(extent/cell_size), at least 1."""
    return tuple(max(1.0, math.floor(e)) if math.isfinite(e := _ratio(h - l, cell_size)) else math.inf
                 for l, h in zip(lo, hi))
