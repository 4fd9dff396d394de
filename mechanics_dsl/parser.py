"""Regions of the scene language as Python values: `RegionDef(kind, constraints)`.

The kinds are those of ``\\region{name}{shape}`` (docs/language.md, "\\region{name}{shape} and its
geometry"), with the same rules:

* ``rectangle`` / ``box`` (synonyms): ``{'x': (a, b), 'y': (a, b)}`` and optionally ``'z'``
  (3D), each with a <= b; a = b on one axis makes a flat wall (not a fluid).
* ``line``: a straight 2D wall from (x[0], y[0]) to (x[1], y[1]): ``{'x': (0, 2), 'y': (0, 0)}``
  is the segment (0, 0) -> (2, 0); no z, and its ends must differ.
* ``circle`` / ``sphere`` (synonyms): ``{'center': (x, y[, z]), 'radius': r}``, r > 0.

Bad input raises ValueError saying what is wrong. `RegionDef.to_mdsl(name)` writes the region as
scene commands, so that a region made here means in a scene exactly what it means here.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from typing import Dict, Mapping, Tuple

__all__ = ["RegionDef", "REGION_KINDS"]

#: The shapes of `\region{name}{shape}`; synonyms share a geometry.
REGION_KINDS: Tuple[str, ...] = ("rectangle", "box", "line", "circle", "sphere")
_AXES = ("x", "y", "z")


def _did_you_mean(word: str, choices) -> str:
    close = difflib.get_close_matches(word, list(choices), n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


def _number(value, what: str) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{what} must be a number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{what} must be finite, got {value!r}")
    return x


def _numbers(value, count, what: str) -> Tuple[float, ...]:
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
        raise ValueError(f"{what} must be a sequence of {count} numbers, got {value!r}")
    if len(value) not in ((count,) if isinstance(count, int) else count):
        want = count if isinstance(count, int) else " or ".join(map(str, count))
        raise ValueError(f"{what} needs {want} numbers, got {len(value)}")
    return tuple(_number(v, what) for v in value)


def _fmt(x: float) -> str:
    return repr(float(x))


@dataclass(frozen=True)
class RegionDef:
    """A region of the scene language: `kind` one of REGION_KINDS, `constraints` its geometry.

    After construction, `constraints` holds floats: axes as (a, b) pairs, `center` as a tuple,
    `radius` as a float."""
    kind: str
    constraints: Mapping[str, object] = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.kind, str) or self.kind not in REGION_KINDS:
            raise ValueError(f"unknown region kind {self.kind!r}{_did_you_mean(str(self.kind), REGION_KINDS)}"
                             f" (kinds: {', '.join(REGION_KINDS)})")
        if not isinstance(self.constraints, Mapping):
            raise ValueError(f"constraints must be a dict, got {type(self.constraints).__name__}")
        allowed = ("center", "radius") if self.is_ball else _AXES
        for key in self.constraints:
            if key not in allowed:
                hint = _did_you_mean(str(key), allowed)
                if not hint and self.is_ball and key in _AXES:
                    hint = "; a circle/sphere takes 'center' and 'radius', not axis constraints"
                elif not hint and not self.is_ball and key in ("center", "radius"):
                    hint = "; only a circle/sphere has a centre and radius"
                raise ValueError(f"a {self.kind} has no constraint {key!r}{hint} "
                                 f"(it takes {', '.join(allowed)})")
        object.__setattr__(self, "constraints", self._validated())

    @property
    def is_ball(self) -> bool:
        return self.kind in ("circle", "sphere")

    @property
    def is_box(self) -> bool:
        return self.kind in ("rectangle", "box")

    def _validated(self) -> Dict[str, object]:
        c = self.constraints
        if self.is_ball:
            for key in ("center", "radius"):
                if key not in c:
                    raise ValueError(f"a {self.kind} needs '{key}'")
            center = _numbers(c["center"], (2, 3), f"the {self.kind}'s center")
            radius = _number(c["radius"], f"the {self.kind}'s radius")
            if not radius > 0:
                raise ValueError(f"the {self.kind}'s radius must be > 0, got {radius:g}")
            return {"center": center, "radius": radius}
        out: Dict[str, object] = {}
        for axis in _AXES:
            if axis not in c:
                if axis == "z":
                    continue
                raise ValueError(f"a {self.kind} needs a constraint on '{axis}'")
            if axis == "z" and self.kind == "line":
                raise ValueError("a line has no z (use a flat box in 3D)")
            a, b = _numbers(c[axis], 2, f"the {self.kind}'s constraint on {axis}")
            if self.is_box and a > b:
                raise ValueError(f"the {self.kind}'s constraint on {axis} has a > b ({a:g} > {b:g}); "
                                 f"write it as ({b:g}, {a:g})")
            out[axis] = (a, b)
        if self.kind == "line" and out["x"][0] == out["x"][1] and out["y"][0] == out["y"][1]:
            raise ValueError("the line's two ends coincide")
        return out

    # -- geometry ------------------------------------------------------------------------------
    @property
    def dim(self) -> int:
        if self.is_ball:
            return len(self.constraints["center"])
        return 3 if "z" in self.constraints else 2

    @property
    def lo(self) -> Tuple[float, ...]:
        """The lower corner of a rectangle/box, or of the bounding box of a line or ball."""
        if self.is_ball:
            return tuple(x - self.constraints["radius"] for x in self.constraints["center"])
        return tuple(min(self.constraints[a]) for a in _AXES[: self.dim])

    @property
    def hi(self) -> Tuple[float, ...]:
        if self.is_ball:
            return tuple(x + self.constraints["radius"] for x in self.constraints["center"])
        return tuple(max(self.constraints[a]) for a in _AXES[: self.dim])

    @property
    def is_flat(self) -> bool:
        """A line, or a box with a zero extent: a wall, never a fluid."""
        if self.kind == "line":
            return True
        if self.is_ball:
            return False
        return any(l == h for l, h in zip(self.lo, self.hi))

    def to_mdsl(self, name: str) -> str:
        """The region as scene commands (`\\region{name}{kind}` and its geometry)."""
        lines = [f"\\region{{{name}}}{{{self.kind}}}"]
        if self.is_ball:
            lines.append("\\center{" + ", ".join(_fmt(x) for x in self.constraints["center"]) + "}")
            lines.append(f"\\radius{{{_fmt(self.constraints['radius'])}}}")
        else:
            for axis in _AXES[: self.dim]:
                a, b = self.constraints[axis]
                lines.append(f"\\constraint{{{axis}}}{{{_fmt(a)}, {_fmt(b)}}}")
        return "\n".join(lines) + "\n"
