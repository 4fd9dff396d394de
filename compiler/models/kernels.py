"""Smoothing kernels, normalised for the scene's dimension; each gives the support radius the
neighbour grid uses (the support's multiple of h is the kernel's, not the scene's)."""
from __future__ import annotations

import math

from .registry import Model, Piece, Runtime, ratio

_PI = math.pi


def _h(c):
    return c["h"]


def _powers():
    """The powers of h the kernel constructors compute."""
    return (
        Runtime("h^2 in the kernel constants", ("h",), lambda c, d: _h(c) * _h(c)),
        Runtime("h^3 in the kernel constants", ("h",), lambda c, d: _h(c) ** 3 if d == 3 else 1.0),
        Runtime("1/h in the kernel", ("h",), lambda c, d: ratio(1.0, _h(c))),
    )


def _wendland_c2_sigma(h: float, dim: int) -> float:
    return ratio(7.0, 4.0 * _PI * h * h) if dim == 2 else ratio(21.0, 16.0 * _PI * h * h * h)


def _cubic_sigma(h: float, dim: int) -> float:
    return ratio(10.0, 7.0 * _PI * h * h) if dim == 2 else ratio(1.0, _PI * h * h * h)


MODELS = (
    Model(
        family="kernel", name="wendland_c2",
        title="Wendland C2, support 2h; no pairing instability (the DualSPHysics default)",
        paper="H. Wendland (1995), Adv. Comput. Math. 4:389-396; with support 2h as in Dehnen & "
              "Aly (2012), MNRAS 425:1068",
        header="mdsl/models/Kernel_Wendland1995.hpp",
        pieces=(Piece("kernel", "mdsl::WendlandC2<dim>", ("h",)),),
        support=2.0,
        peak_gradient=lambda h, dim: ratio(5.0 * _wendland_c2_sigma(h, dim), h * h),
        runtime=_powers() + (
            Runtime("the kernel normalisation", ("h",), lambda c, d: _wendland_c2_sigma(_h(c), d)),
            Runtime("the kernel gradient factor (normalisation/h^2)", ("h",),
                    lambda c, d: ratio(-5.0 * _wendland_c2_sigma(_h(c), d), _h(c) * _h(c))),
        ),
    ),
    Model(
        family="kernel", name="cubic_spline",
        title="cubic B-spline (M4), support 2h",
        paper="J. J. Monaghan & J. C. Lattanzio (1985), Astron. Astrophys. 149:135-143",
        header="mdsl/models/Kernel_MonaghanLattanzio1985.hpp",
        pieces=(Piece("kernel", "mdsl::CubicSpline<dim>", ("h",)),),
        support=2.0,
        peak_gradient=lambda h, dim: ratio(3.0 * _cubic_sigma(h, dim), h * h),
        runtime=_powers() + (
            Runtime("the kernel normalisation", ("h",), lambda c, d: _cubic_sigma(_h(c), d)),
            Runtime("the kernel gradient factor (normalisation/h^2)", ("h",),
                    lambda c, d: ratio(-3.0 * _cubic_sigma(_h(c), d), _h(c) * _h(c))),
        ),
    ),
)
