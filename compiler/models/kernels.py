"""Smoothing kernels, normalised for the scene's dimension; each gives the support radius the
neighbour grid uses (the support's multiple of h is the kernel's, not the scene's), the value W,
the gradient factor F = W'/r and the Laplacian L = W'' + (d-1) W'/r
(include/mdsl/models/Kernel_*.hpp).

`runtime` mirrors what each kernel's constructor computes from h in constexpr, in the order of
its C++ operations, so that ir/quantities.py can refuse an h whose constants leave the range of
the solver's `real` before g++ does."""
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


def _q_kernel_runtime(sigma, gradient):
    """Runtime values of a kernel written in q = r/h: its normalisation `sigma(h, dim)` and its
    gradient factor `gradient(h, dim)` (normalisation times a number over h^2)."""
    return _powers() + (
        Runtime("the kernel normalisation", ("h",), lambda c, d: sigma(_h(c), d)),
        Runtime("the kernel gradient factor (normalisation/h^2)", ("h",),
                lambda c, d: gradient(_h(c), d)),
    )


# --- Wendland C2 and C4 (Kernel_Wendland1995.hpp) ----------------------------------------

def _wendland_c2_sigma(h: float, dim: int) -> float:
    return ratio(7.0, 4.0 * _PI * h * h) if dim == 2 else ratio(21.0, 16.0 * _PI * h * h * h)


def _wendland_c4_sigma(h: float, dim: int) -> float:
    return ratio(9.0, 4.0 * _PI * h * h) if dim == 2 else ratio(495.0, 256.0 * _PI * h * h * h)


def _wendland_c2_gradient(h: float, dim: int) -> float:
    return ratio(-5.0 * _wendland_c2_sigma(h, dim), h * h)


def _wendland_c4_gradient(h: float, dim: int) -> float:
    return ratio(-14.0 * _wendland_c4_sigma(h, dim), 3.0 * h * h)


# --- splines (Kernel_MonaghanLattanzio1985.hpp, Kernel_Morris1997.hpp) -------------------

def _cubic_sigma(h: float, dim: int) -> float:
    return ratio(10.0, 7.0 * _PI * h * h) if dim == 2 else ratio(1.0, _PI * h * h * h)


def _quintic_sigma(h: float, dim: int) -> float:
    return ratio(7.0, 478.0 * _PI * h * h) if dim == 2 else ratio(1.0, 120.0 * _PI * h * h * h)


# --- Mueller et al. 2003 (Kernel_Muller2003.hpp), in the support H = 2h ---------------------------

def _muller_power(h: float, n: int) -> float:
    """pi H^n as the constructor computes it, pi * H * H * ... (H = 2h)."""
    out = _PI
    for _ in range(n):
        out *= 2.0 * h
    return out


def _muller_poly6(h: float, dim: int) -> float:
    return ratio(4.0, _muller_power(h, 2)) if dim == 2 else ratio(315.0, 64.0 * _muller_power(h, 3))


def _muller_spiky_gradient(h: float, dim: int) -> float:
    """-3 sigma_spiky / H^2."""
    return ratio(-30.0, _muller_power(h, 4)) if dim == 2 else ratio(-45.0, _muller_power(h, 5))


def _muller_viscosity_laplacian(h: float, dim: int) -> float:
    return ratio(40.0, _muller_power(h, 4)) if dim == 2 else ratio(45.0, _muller_power(h, 5))


#: MullerKernels::s_floor: below r = s_floor H the Spiky F is held at its value there.
MULLER_S_FLOOR = 1e-3


def _muller_peak(h: float, dim: int) -> float:
    """max |W_spiky'| / h = 3 sigma_spiky / (H h) = 2 |F coefficient| (F itself is unbounded
    at r = 0; W_spiky' is largest there)."""
    return 2.0 * abs(_muller_spiky_gradient(h, dim))


def _muller_runtime():
    def power(n: int, dims=(2, 3)):
        return Runtime(f"pi H^{n} in the Mueller kernel constants", ("h",),
                       lambda c, d: _muller_power(_h(c), n) if d in dims else 1.0)
    return (
        Runtime("H = 2h, the support in the Mueller kernel constants", ("h",),
                lambda c, d: 2.0 * _h(c)),
        Runtime("1/H in the Mueller kernels", ("h",), lambda c, d: ratio(1.0, 2.0 * _h(c))),
        power(2), power(3), power(4), power(5, dims=(3,)),
        Runtime("the Poly6 normalisation", ("h",), lambda c, d: _muller_poly6(_h(c), d)),
        Runtime("the Spiky gradient factor", ("h",), lambda c, d: _muller_spiky_gradient(_h(c), d)),
        Runtime("the Spiky gradient factor at its floor r = 0.001 H", ("h",),
                lambda c, d: ratio(_muller_spiky_gradient(_h(c), d), MULLER_S_FLOOR)),
        Runtime("the viscosity kernel's Laplacian factor", ("h",),
                lambda c, d: _muller_viscosity_laplacian(_h(c), d)),
    )


MODELS = (
    Model(
        family="kernel", name="wendland_c2",
        lanes=True,
        title="Wendland C2, support 2h; no pairing instability (the DualSPHysics default)",
        paper="H. Wendland (1995), Adv. Comput. Math. 4:389-396; with support 2h as in Dehnen & "
              "Aly (2012), MNRAS 425:1068",
        header="mdsl/models/Kernel_Wendland1995.hpp",
        pieces=(Piece("kernel", "mdsl::WendlandC2<dim>", ("h",)),),
        support=2.0,
        peak_gradient=lambda h, dim: ratio(5.0 * _wendland_c2_sigma(h, dim), h * h),
        runtime=_q_kernel_runtime(_wendland_c2_sigma, _wendland_c2_gradient),
    ),
    Model(
        family="kernel", name="wendland_c4",
        lanes=True,
        title="Wendland C4, support 2h; smoother than C2, for more neighbours (h/dx above 1.5)",
        paper="H. Wendland (1995), Adv. Comput. Math. 4:389-396; with support 2h as in Dehnen & "
              "Aly (2012), MNRAS 425:1068, Table 1",
        header="mdsl/models/Kernel_Wendland1995.hpp",
        pieces=(Piece("kernel", "mdsl::WendlandC4<dim>", ("h",)),),
        support=2.0,
        peak_gradient=lambda h, dim: ratio(14.0 * _wendland_c4_sigma(h, dim), 3.0 * h * h),
        runtime=_q_kernel_runtime(_wendland_c4_sigma, _wendland_c4_gradient),
    ),
    Model(
        family="kernel", name="cubic_spline",
        title="cubic B-spline (M4), support 2h",
        paper="J. J. Monaghan & J. C. Lattanzio (1985), Astron. Astrophys. 149:135-143",
        header="mdsl/models/Kernel_MonaghanLattanzio1985.hpp",
        pieces=(Piece("kernel", "mdsl::CubicSpline<dim>", ("h",)),),
        support=2.0,
        peak_gradient=lambda h, dim: ratio(3.0 * _cubic_sigma(h, dim), h * h),
        runtime=_q_kernel_runtime(_cubic_sigma,
                                  lambda h, d: ratio(-3.0 * _cubic_sigma(h, d), h * h)),
    ),
    Model(
        family="kernel", name="quintic_spline",
        title="quintic B-spline (M6), support 3h; closer to a Gaussian than the cubic spline",
        paper="J. P. Morris, P. J. Fox & Y. Zhu (1997), J. Comput. Phys. 136:214-226",
        header="mdsl/models/Kernel_Morris1997.hpp",
        pieces=(Piece("kernel", "mdsl::QuinticSpline<dim>", ("h",)),),
        support=3.0,
        peak_gradient=lambda h, dim: ratio(120.0 * _quintic_sigma(h, dim), h * h),
        runtime=_q_kernel_runtime(_quintic_sigma,
                                  lambda h, d: ratio(_quintic_sigma(h, d), h * h)),
    ),
    Model(
        family="kernel", name="muller2003",
        title="Mueller et al.'s set, support 2h: Poly6 for W, the Spiky gradient for F, the "
              "viscosity kernel's Laplacian for L (their h is the support, 2h here)",
        paper="M. Mueller, D. Charypar & M. Gross (2003), Proc. ACM SIGGRAPH/Eurographics Symp. "
              "Computer Animation (SCA), 154-159, eqs. (20)-(22)",
        header="mdsl/models/Kernel_Muller2003.hpp",
        pieces=(Piece("kernel", "mdsl::MullerKernels<dim>", ("h",)),),
        support=2.0,
        peak_gradient=_muller_peak,
        runtime=_muller_runtime(),
    ),
)
