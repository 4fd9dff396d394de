"""`ParticleGenerator`: the particles mdsl's solver makes for a region, as NumPy arrays.

Each function below is the NumPy form of the lattice function of the same name in
`include/mdsl/geometry.hpp` (the counts of which `mdsl/ir/lattice.py` predicts), with the same
arithmetic in the same order, so that the positions equal the solver's own to the last bit
(tests/python/test_api_codegen.py compares them with a solver's first snapshot):

* fluid (`generate`): a rectangle/box gets round(extent/dx) points per axis at
  lo + (i + 1/2) dx (cell-centred, axis x fastest, the solver's id order); a circle/sphere the
  cells of the lattice c + (i + 1/2) dx with |p - c| < r.
* walls (`generate_boundary`, `generate_walls`): the rows `\\boundary{region}` makes
  (docs/language.md, "How a wall becomes particles"). A flat wall (a line, a box with a zero
  extent) puts its rows on the side away from the fluid, so it needs the fluid region; its rows
  are placed by the compiler's own lowering (`mdsl.ir.lower`) of a scene holding the fluid and
  the wall. Solid walls (a box, a ball) keep the `layers` rows under their surface.
"""
from __future__ import annotations

import math
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ._checks import positive_number
from .parser import RegionDef

__all__ = ["ParticleGenerator"]

#: Wall layers when none are given: ceil(2h/dx) at the language's default spacing dx = h/1.3.
DEFAULT_LAYERS = 3


def _lround(x: float) -> int:
    """C's lround: halves away from zero."""
    return int(math.copysign(math.floor(abs(x) + 0.5), x))


def _check_spacing(spacing) -> float:
    return positive_number(spacing, "spacing")


def _check_layers(layers) -> int:
    if layers is None:
        return DEFAULT_LAYERS
    if isinstance(layers, bool) or not float(layers).is_integer() or layers < 1:
        raise ValueError(f"layers must be a whole number >= 1, got {layers!r}")
    return int(layers)


def _index_grid(n: Sequence[int]) -> np.ndarray:
    """Every index of [0, n_0) x ... x [0, n_{D-1}), axis 0 fastest (geometry.hpp's
    for_each_index), as an (N, D) int array."""
    if any(k <= 0 for k in n):
        return np.zeros((0, len(n)), dtype=np.int64)
    grids = np.meshgrid(*[np.arange(k) for k in reversed(n)], indexing="ij")
    return np.stack([g.ravel() for g in reversed(grids)], axis=1)


def _norm(d: np.ndarray) -> np.ndarray:
    """Eigen's norm of fixed-size rows: sqrt of the squares summed left to right."""
    s = d[:, 0] * d[:, 0]
    for k in range(1, d.shape[1]):
        s = s + d[:, k] * d[:, k]
    return np.sqrt(s)


# --- geometry.hpp in NumPy ---------------------------------------------------------------------

def fill_box(lo, hi, dx: float) -> np.ndarray:
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    n = [_lround((h - l) / dx) for l, h in zip(lo, hi)]
    i = _index_grid(n)
    return lo + (i + 0.5) * dx


def _ball_cells(c, R: float, dx: float) -> Tuple[np.ndarray, np.ndarray]:
    c = np.asarray(c, float)
    m = int(math.ceil(R / dx)) + 1
    i = _index_grid([2 * m] * len(c))
    p = c + ((i - m) + 0.5) * dx
    return p, _norm(p - c)


def fill_ball(c, R: float, dx: float) -> np.ndarray:
    p, r = _ball_cells(c, R, dx)
    return p[r < R]


def wall_segment(a, b, away, dx: float, layers: int) -> np.ndarray:
    a, b, away = (np.asarray(v, float) for v in (a, b, away))
    ab = b - a
    length = math.sqrt(ab[0] * ab[0] + ab[1] * ab[1])
    u = ab / length
    normal = away - (away[0] * u[0] + away[1] * u[1]) * u
    normal = normal / math.sqrt(normal[0] * normal[0] + normal[1] * normal[1])
    rows = []
    for k in range(layers):
        grow = k * dx
        start = a + grow * normal - grow * u
        end = b + grow * normal + grow * u
        segments = max(1, _lround((length + 2 * grow) / dx))
        s = np.arange(segments + 1) / segments
        rows.append(start + s[:, None] * (end - start))
    return np.concatenate(rows)


def wall_flat_box_periodic(lo, hi, away, periodic, dx: float, layers: int) -> np.ndarray:
    lo, hi, away = (np.asarray(v, float) for v in (lo, hi, away))
    dim = len(lo)
    normal_axis = next(d for d in range(dim) if hi[d] == lo[d])
    side = 1.0 if away[normal_axis] > 0 else -1.0
    rows = []
    for k in range(layers):
        grow = k * dx
        n, start, step = [], np.empty(dim), np.empty(dim)
        for d in range(dim):
            if d == normal_axis:
                n.append(1)
                start[d], step[d] = lo[d] + side * grow, 0.0
            elif periodic[d]:
                n.append(_lround((hi[d] - lo[d]) / dx))
                start[d], step[d] = lo[d] + 0.5 * dx, dx
            else:
                extent = hi[d] - lo[d] + 2 * grow
                n.append(max(1, _lround(extent / dx)) + 1)
                start[d], step[d] = lo[d] - grow, extent / (n[-1] - 1)
        rows.append(start + _index_grid(n) * step)
    return np.concatenate(rows)


def wall_flat_box(lo, hi, away, dx: float, layers: int) -> np.ndarray:
    return wall_flat_box_periodic(lo, hi, away, (False,) * len(lo), dx, layers)


def wall_solid_box(lo, hi, dx: float, layers: int) -> np.ndarray:
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    extent = hi - lo
    n = np.array([max(1, _lround(e / dx)) for e in extent])
    step = extent / n
    i = _index_grid(list(n))
    depth = np.min(np.minimum(i, n - 1 - i), axis=1)
    i = i[depth <= layers - 1]
    return lo + (i + 0.5) * step


def wall_solid_ball(c, R: float, dx: float, layers: int) -> np.ndarray:
    inner = R - layers * dx
    p, r = _ball_cells(c, R, dx)
    return p[(r >= inner) & (r < R)]


def remove_near_duplicates(points: np.ndarray, tol: float) -> np.ndarray:
    """Every point within `tol` of an earlier kept one removed, the order kept (geometry.hpp)."""
    kept: List[int] = []
    cells: Dict[tuple, List[int]] = {}
    tol2 = tol * tol
    dim = points.shape[1]
    offsets = _index_grid([3] * dim) - 1
    keys = np.floor(points / tol).astype(np.int64)
    for idx in range(len(points)):
        p, key = points[idx], keys[idx]
        duplicate = False
        for o in offsets:
            for j in cells.get(tuple(key + o), ()):
                d = points[j] - p
                if float(np.dot(d, d)) <= tol2:
                    duplicate = True
                    break
            if duplicate:
                break
        if not duplicate:
            kept.append(idx)
            cells.setdefault(tuple(key), []).append(idx)
    return points[kept]


def evaluate(generator: str, args: Dict[str, object], dx: float, layers: int) -> np.ndarray:
    """The points of one generator call of the solver (an `mdsl.ir.ParticleSource`)."""
    if generator == "fill_box":
        return fill_box(args["lo"], args["hi"], dx)
    if generator == "fill_ball":
        return fill_ball(args["center"], args["radius"], dx)
    if generator == "wall_segment":
        return wall_segment(args["a"], args["b"], args["away"], dx, layers)
    if generator == "wall_flat_box":
        return wall_flat_box(args["lo"], args["hi"], args["away"], dx, layers)
    if generator == "wall_flat_box_periodic":
        return wall_flat_box_periodic(args["lo"], args["hi"], args["away"], args["periodic"], dx,
                                      layers)
    if generator == "wall_solid_box":
        return wall_solid_box(args["lo"], args["hi"], dx, layers)
    if generator == "wall_solid_ball":
        return wall_solid_ball(args["center"], args["radius"], dx, layers)
    if generator == "points":
        return np.asarray(args["points"], float)
    raise ValueError(f"no particle lattice for generator {generator!r}")


def _region(region) -> RegionDef:
    if not isinstance(region, RegionDef):
        raise ValueError(f"expected a mechanics_dsl.parser.RegionDef, got {type(region).__name__}")
    return region


def _fluid_rules(region: RegionDef, dx: float) -> None:
    """The language's rules for the fluid's region (docs/language.md, \\fluid)."""
    if region.is_flat:
        what = "a line" if region.kind == "line" else "a flat box"
        raise ValueError(f"{what} cannot hold fluid (it is a wall: use generate_boundary)")
    if region.is_ball:
        if region.constraints["radius"] < 0.5 * dx:
            raise ValueError(f"the {region.kind}'s radius {region.constraints['radius']:g} is below "
                             f"half the spacing ({0.5 * dx:g}): no particle fits")
    else:
        for axis, l, h in zip("xyz", region.lo, region.hi):
            if _lround((h - l) / dx) < 1:
                raise ValueError(f"the {region.kind} is {h - l:g} long along {axis}, less than half "
                                 f"the spacing {dx:g}: no particle fits")


def _lowered_walls(walls: Sequence[RegionDef], fluid: RegionDef, dx: float, layers: int):
    """The solver's generator calls for `walls` next to `fluid`, from the compiler's lowering
    of a scene holding them (the side of each flat wall, its half-spacing offsets)."""
    from mdsl.diagnostics import DiagnosticSink, UserError, render_all
    from mdsl.ir import lower
    from mdsl.pipeline import front_end

    text = ["\\system{particles}", fluid.to_mdsl("fluid"),
            "\\fluid{water}{fluid}", "\\density{1000}", f"\\spacing{{{dx!r}}}",
            f"\\smoothing{{{1.3 * dx!r}}}", "\\soundspeed{10}", f"\\parameter{{layers}}{{{layers}}}"]
    for k, w in enumerate(walls):
        text += [w.to_mdsl(f"wall{k}"), f"\\boundary{{wall{k}}}"]
    text = "\n".join(text) + "\n"
    sink = DiagnosticSink()
    try:
        scene = front_end(text, "<ParticleGenerator>", sink)
        program = lower.lower(scene, sink)
        sink.raise_if_errors()
    except UserError as e:
        raise ValueError("these regions do not make walls mdsl accepts:\n"
                         + render_all(e.diagnostics, {"<ParticleGenerator>": text})) from None
    return [s for s in program.sources if s.role == "wall"]


class ParticleGenerator:
    """The particles of a region at a spacing, as the solver generates them."""

    @staticmethod
    def generate(region: RegionDef, spacing: float) -> np.ndarray:
        """The fluid particles the solver makes for `region` (\\fluid{...}{region}) at
        `\\spacing{spacing}`: an (n, dim) array in the solver's id order."""
        region, dx = _region(region), _check_spacing(spacing)
        _fluid_rules(region, dx)
        if region.is_ball:
            return fill_ball(region.constraints["center"], region.constraints["radius"], dx)
        return fill_box(region.lo, region.hi, dx)

    @staticmethod
    def generate_boundary(region: RegionDef, spacing: float, layers: Optional[int] = None, *,
                          fluid: Optional[RegionDef] = None) -> np.ndarray:
        """The wall particles `\\boundary{region}` makes: `layers` rows (default 3). A flat
        wall needs the `fluid` region: its rows go on the side away from it."""
        return ParticleGenerator.generate_walls([region], spacing, layers, fluid=fluid,
                                                merge=False)

    @staticmethod
    def generate_walls(regions: Sequence[RegionDef], spacing: float,
                       layers: Optional[int] = None, *, fluid: Optional[RegionDef] = None,
                       merge: bool = True) -> np.ndarray:
        """The wall particles of several `\\boundary` regions, in order; with `merge` (as the
        solver does) a particle closer than spacing/2 to an earlier one is dropped."""
        dx, n_layers = _check_spacing(spacing), _check_layers(layers)
        regions = [_region(r) for r in regions]
        if not regions:
            raise ValueError("no wall regions given")
        dims = {r.dim for r in regions} | ({_region(fluid).dim} if fluid is not None else set())
        if len(dims) > 1:
            raise ValueError("all regions must have the same dimension (2D or 3D)")
        if fluid is not None:
            _fluid_rules(fluid, dx)
            sources = [(s.generator, dict(s.args)) for s in _lowered_walls(regions, fluid, dx, n_layers)]
        else:
            sources = []
            for r in regions:
                if r.is_flat:
                    raise ValueError(f"a flat wall ({r.kind}) puts its rows on the side away from "
                                     "the fluid: pass fluid=RegionDef(...)")
                if r.is_ball:
                    sources.append(("wall_solid_ball", {"center": r.constraints["center"],
                                                        "radius": r.constraints["radius"]}))
                else:
                    sources.append(("wall_solid_box", {"lo": r.lo, "hi": r.hi}))
        points = np.concatenate([evaluate(g, a, dx, n_layers) for g, a in sources])
        return remove_near_duplicates(points, 0.5 * dx) if merge else points
