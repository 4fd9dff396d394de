"""SPH smoothing kernels in vectorised NumPy: the kernels of mdsl's registry
(`mdsl/models/kernels.py`), with the formulas and normalisation constants of the C++ runtime
(`include/mdsl/models/Kernel_*.hpp`), for reading, plotting and prototyping beside the solver.

Conventions (the same as the solver's):

* ``h`` is mdsl's smoothing length, the number of ``\\smoothing{h}``. Every kernel but the
  quintic spline reaches zero at r = 2h (the quintic at 3h). The Mueller et al. (2003) set
  (``poly6``, ``spiky``, ``viscosity``), whose paper calls the *support* radius "h", is mapped
  onto mdsl's h as support H = 2h, exactly as ``mdsl::MullerKernels`` does; so
  ``SPHKernels.poly6(r, 0.01)`` is the Poly6 of Mueller's paper with their h = 0.02.
* ``dim`` is the number of space dimensions the kernel is normalised for: 1, 2 or 3. The default
  is 2, the dimension of the seed page's dam break. The C++ runtime has 2D and 3D only; the 1D
  constants here are worked out for the same radial functions (unit integral over the line,
  tested numerically) and have no C++ counterpart.
* ``r`` is a distance, or an array of distances of any shape (r >= 0). Values and Laplacians
  have the shape of ``r``.
* Gradients: ``*_gradient(r, h)`` with distances returns the radial derivative dW/dr (<= 0),
  the shape of ``r``. With ``vectors=True``, ``r`` is an array of separation vectors
  r_ij = x_i - x_j with a trailing axis of length ``dim`` (shape ``(..., dim)``), and the result
  is grad_i W_ij = F(|r_ij|) r_ij, of the same shape. F(r) = W'(r)/r is the solver's
  ``kernel.F`` (``Kernel.F`` here), finite at r = 0 for every kernel but the Spiky, whose F is
  held at its value at r = 0.001 H below that distance (as in the C++), so its gradient falls
  linearly to zero at r = 0.
* Laplacians are L(r) = W'' + (dim - 1) W'/r, the solver's ``kernel.L``.

The kernels of the registry, by name (``SPHKernels.get(name, dim)``):

=================  ===========================  ===========================================
name               value / gradient / Laplacian  paper
=================  ===========================  ===========================================
``wendland_c2``    ``wendland_c2*``              Wendland (1995), support 2h (Dehnen & Aly 2012)
``wendland_c4``    ``wendland_c4*``              Wendland (1995), support 2h
``cubic_spline``   ``cubic_spline*``             Monaghan & Lattanzio (1985), M4
``quintic_spline`` ``quintic_spline*``           Morris, Fox & Zhu (1997), M6, support 3h
``muller2003``     ``poly6`` / ``spiky_gradient`` Mueller, Charypar & Gross (2003),
                   / ``viscosity_laplacian``     eqs. (20)-(22), support H = 2h
=================  ===========================  ===========================================
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Dict, Tuple

import numpy as np

from .._checks import positive_number

__all__ = ["SPHKernels", "Kernel", "KERNEL_NAMES"]

_PI = math.pi

#: MullerKernels::s_floor: below r = s_floor H the Spiky F is held at its value there.
MULLER_S_FLOOR = 1e-3


def _check_dim(dim) -> int:
    if isinstance(dim, bool) or not isinstance(dim, (int, np.integer)) or int(dim) not in (1, 2, 3):
        raise ValueError(f"dim must be 1, 2 or 3, got {dim!r}")
    return int(dim)


def _check_h(h) -> float:
    return positive_number(h, "the smoothing length h")


def _distances(r) -> np.ndarray:
    a = np.asarray(r, dtype=float)
    if np.any(a < 0):
        raise ValueError("distances r must be >= 0 (for separation vectors pass vectors=True)")
    return a


def _clamp0(x: np.ndarray) -> np.ndarray:
    return np.maximum(x, 0.0)


def _outer_q(q: np.ndarray) -> np.ndarray:
    """max(q, 1): the outer branches divide by it, never by 0 (as in the C++)."""
    return np.maximum(q, 1.0)


# --- normalisations, as the C++ constructors compute them (1D: worked out here) ---------------

def _wendland_c2_sigma(h: float, dim: int) -> float:
    # 1D: the integral of (1-s)^4 (1+4s) over [-1, 1] is 2/3, so alpha_1 = 3/(2H) = 3/(4h).
    return {1: 3.0 / (4.0 * h), 2: 7.0 / (4.0 * _PI * h * h), 3: 21.0 / (16.0 * _PI * h * h * h)}[dim]


def _wendland_c4_sigma(h: float, dim: int) -> float:
    # 1D: the integral of (1-s)^6 (1+6s+35/3 s^2) over [-1, 1] is 16/27: alpha_1 = 27/(32h).
    return {1: 27.0 / (32.0 * h), 2: 9.0 / (4.0 * _PI * h * h),
            3: 495.0 / (256.0 * _PI * h * h * h)}[dim]


def _cubic_sigma(h: float, dim: int) -> float:
    return {1: 2.0 / (3.0 * h), 2: 10.0 / (7.0 * _PI * h * h), 3: 1.0 / (_PI * h * h * h)}[dim]


def _quintic_sigma(h: float, dim: int) -> float:
    return {1: 1.0 / (120.0 * h), 2: 7.0 / (478.0 * _PI * h * h),
            3: 1.0 / (120.0 * _PI * h * h * h)}[dim]


def _muller_poly6(H: float, dim: int) -> float:
    # 1D: the integral of (1 - s^2)^3 over [-1, 1] is 32/35.
    return {1: 35.0 / (32.0 * H), 2: 4.0 / (_PI * H * H), 3: 315.0 / (64.0 * _PI * H * H * H)}[dim]


def _muller_spiky_gradient(H: float, dim: int) -> float:
    """-3 sigma_spiky / H^2; sigma_spiky = 2/H (1D), 10/(pi H^2), 15/(pi H^3)."""
    return {1: -6.0 / (H * H * H), 2: -30.0 / (_PI * H * H * H * H),
            3: -45.0 / (_PI * H * H * H * H * H)}[dim]


def _muller_viscosity_laplacian(H: float, dim: int) -> float:
    # 1D: W'' = c (1 - s)/H^2 with W(H) = W'(H) = 0 gives W = c/6 (1 - s)^3, unit integral for
    # c = 12/H; L = 12/H^3 (1 - s).
    return {1: 12.0 / (H * H * H), 2: 40.0 / (_PI * H * H * H * H),
            3: 45.0 / (_PI * H * H * H * H * H)}[dim]


# --- the kernels: each (W, F, L) as functions of (r, h, dim) ----------------------------------

def _wendland_c2_W(r, h, dim):
    q = r * (1.0 / h)
    t = _clamp0(1.0 - 0.5 * q)
    t2 = t * t
    return _wendland_c2_sigma(h, dim) * t2 * t2 * (2.0 * q + 1.0)


def _wendland_c2_F(r, h, dim):
    t = _clamp0(1.0 - 0.5 * r * (1.0 / h))
    return -5.0 * _wendland_c2_sigma(h, dim) / (h * h) * t * t * t


def _wendland_c2_L(r, h, dim):
    q = r * (1.0 / h)
    t = _clamp0(1.0 - 0.5 * q)
    return -5.0 * _wendland_c2_sigma(h, dim) / (h * h) * t * t * (1.0 - 2.0 * q + (dim - 1) * t)


def _wendland_c4_W(r, h, dim):
    q = r * (1.0 / h)
    t = _clamp0(1.0 - 0.5 * q)
    t2 = t * t
    return _wendland_c4_sigma(h, dim) * t2 * t2 * t2 * (1.0 + 3.0 * q + 35.0 / 12.0 * q * q)


def _wendland_c4_F(r, h, dim):
    q = r * (1.0 / h)
    t = _clamp0(1.0 - 0.5 * q)
    t2 = t * t
    return -14.0 * _wendland_c4_sigma(h, dim) / (3.0 * h * h) * t2 * t2 * t * (1.0 + 2.5 * q)


def _wendland_c4_L(r, h, dim):
    q = r * (1.0 / h)
    t = _clamp0(1.0 - 0.5 * q)
    t2 = t * t
    return (-14.0 * _wendland_c4_sigma(h, dim) / (3.0 * h * h) * t2 * t2
            * (1.0 + 2.0 * q - 8.75 * q * q + (dim - 1) * t * (1.0 + 2.5 * q)))


def _cubic_W(r, h, dim):
    q = r * (1.0 / h)
    a = _clamp0(2.0 - q)
    b = _clamp0(1.0 - q)
    return _cubic_sigma(h, dim) * (0.25 * a * a * a - b * b * b)


def _cubic_F(r, h, dim):
    q = r * (1.0 / h)
    a = _clamp0(2.0 - q)
    inner = -3.0 + 2.25 * q
    outer = -0.75 * a * a / _outer_q(q)
    return _cubic_sigma(h, dim) / (h * h) * np.where(q < 1.0, inner, outer)


def _cubic_L(r, h, dim):
    q = r * (1.0 / h)
    a = _clamp0(2.0 - q)
    inner = -3.0 + 4.5 * q + (dim - 1) * (-3.0 + 2.25 * q)
    outer = 1.5 * a + (dim - 1) * (-0.75 * a * a / _outer_q(q))
    return _cubic_sigma(h, dim) / (h * h) * np.where(q < 1.0, inner, outer)


def _quintic_W(r, h, dim):
    q = r * (1.0 / h)
    a, b, c = _clamp0(3.0 - q), _clamp0(2.0 - q), _clamp0(1.0 - q)
    a2, b2, c2 = a * a, b * b, c * c
    return _quintic_sigma(h, dim) * (a2 * a2 * a - 6.0 * b2 * b2 * b + 15.0 * c2 * c2 * c)


def _quintic_g_over_q_inner(q):
    return -120.0 + q * q * (120.0 - 50.0 * q)


def _quintic_g_outer(q):
    a, b = _clamp0(3.0 - q), _clamp0(2.0 - q)
    a2, b2 = a * a, b * b
    return -5.0 * a2 * a2 + 30.0 * b2 * b2


def _quintic_F(r, h, dim):
    q = r * (1.0 / h)
    return _quintic_sigma(h, dim) / (h * h) * np.where(
        q < 1.0, _quintic_g_over_q_inner(q), _quintic_g_outer(q) / _outer_q(q))


def _quintic_L(r, h, dim):
    q = r * (1.0 / h)
    inner = -120.0 + q * q * (360.0 - 200.0 * q) + (dim - 1) * _quintic_g_over_q_inner(q)
    a, b = _clamp0(3.0 - q), _clamp0(2.0 - q)
    outer = 20.0 * a * a * a - 120.0 * b * b * b + (dim - 1) * _quintic_g_outer(q) / _outer_q(q)
    return _quintic_sigma(h, dim) / (h * h) * np.where(q < 1.0, inner, outer)


def _poly6_W(r, h, dim):
    H = 2.0 * h
    s = r * (1.0 / (2.0 * h))
    u = _clamp0(1.0 - s * s)
    return _muller_poly6(H, dim) * u * u * u


def _spiky_F(r, h, dim):
    H = 2.0 * h
    s = r * (1.0 / (2.0 * h))
    u = _clamp0(1.0 - s)
    return _muller_spiky_gradient(H, dim) * u * u / np.maximum(s, MULLER_S_FLOOR)


def _viscosity_L(r, h, dim):
    H = 2.0 * h
    return _muller_viscosity_laplacian(H, dim) * _clamp0(1.0 - r * (1.0 / (2.0 * h)))


def _spiky_W(r, h, dim):
    H = 2.0 * h
    u = _clamp0(1.0 - r * (1.0 / (2.0 * h)))
    return -_muller_spiky_gradient(H, dim) * H * H / 3.0 * u * u * u


def _viscosity_W(r, h, dim):
    H = 2.0 * h
    s = r * (1.0 / (2.0 * h))
    c = _muller_viscosity_laplacian(H, dim) * H * H
    inside = s < 1.0
    s_in = np.where(inside, s, 0.5)        # no log(0) or 1/0 outside the support or at r = 0
    with np.errstate(divide="ignore"):
        if dim == 3:
            w = c / 6.0 * (-0.5 * s_in ** 3 + s_in * s_in + 0.5 / s_in - 1.0)
        elif dim == 2:
            w = c * (0.25 * s_in * s_in - s_in ** 3 / 9.0 - np.log(s_in) / 6.0 - 5.0 / 36.0)
        else:
            w = c / 6.0 * (1.0 - s_in) ** 3
    return np.where(inside, w, 0.0)


@dataclass(frozen=True)
class Kernel:
    """One kernel of the registry in one dimension: W, F = W'/r, L = W'' + (dim-1) W'/r.

    ``support_factor`` is the support radius in units of h (2, or 3 for the quintic spline)."""
    name: str
    dim: int
    support_factor: float
    _W: Callable
    _F: Callable
    _L: Callable
    paper: str = ""

    def support(self, h) -> float:
        return self.support_factor * _check_h(h)

    def W(self, r, h):
        return self._W(_distances(r), _check_h(h), self.dim)

    def F(self, r, h):
        """W'(r)/r, the solver's kernel.F: grad_i W_ij = F(r_ij) r_ij."""
        return self._F(_distances(r), _check_h(h), self.dim)

    def L(self, r, h):
        return self._L(_distances(r), _check_h(h), self.dim)

    def dWdr(self, r, h):
        """The radial derivative W'(r) = F(r) r (<= 0)."""
        r = _distances(r)
        return self._F(r, _check_h(h), self.dim) * r

    def gradient(self, r, h, vectors: bool = False):
        """dW/dr of distances, or with ``vectors=True`` grad_i W_ij = F(|r_ij|) r_ij of
        separation vectors of shape (..., dim)."""
        if not vectors:
            return self.dWdr(r, h)
        rij = np.asarray(r, dtype=float)
        if rij.ndim == 0 or rij.shape[-1] != self.dim:
            raise ValueError(f"separation vectors need a trailing axis of length dim = {self.dim}, "
                             f"got shape {rij.shape}")
        dist = np.sqrt(np.sum(rij * rij, axis=-1))
        return self._F(dist, _check_h(h), self.dim)[..., None] * rij

    laplacian = L
    value = W


_KERNELS: Dict[str, Tuple[float, Callable, Callable, Callable, str]] = {
    "wendland_c2": (2.0, _wendland_c2_W, _wendland_c2_F, _wendland_c2_L,
                    "H. Wendland (1995), Adv. Comput. Math. 4:389-396"),
    "wendland_c4": (2.0, _wendland_c4_W, _wendland_c4_F, _wendland_c4_L,
                    "H. Wendland (1995), Adv. Comput. Math. 4:389-396"),
    "cubic_spline": (2.0, _cubic_W, _cubic_F, _cubic_L,
                     "J. J. Monaghan & J. C. Lattanzio (1985), Astron. Astrophys. 149:135-143"),
    "quintic_spline": (3.0, _quintic_W, _quintic_F, _quintic_L,
                       "J. P. Morris, P. J. Fox & Y. Zhu (1997), J. Comput. Phys. 136:214-226"),
    "muller2003": (2.0, _poly6_W, _spiky_F, _viscosity_L,
                   "M. Mueller, D. Charypar & M. Gross (2003), SCA, eqs. (20)-(22)"),
}

#: The registry's kernel names (``\\kernel{name}``), in the registry's order.
KERNEL_NAMES: Tuple[str, ...] = tuple(_KERNELS)


def _suggest(name: str) -> str:
    import difflib
    close = difflib.get_close_matches(name, KERNEL_NAMES, n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


class SPHKernels:
    """The registry's SPH kernels as static methods (see the module's docstring for the
    conventions: h the smoothing length, dim 1/2/3 with default 2, distances or vectors)."""

    DEFAULT_DIM = 2

    @staticmethod
    def names() -> Tuple[str, ...]:
        return KERNEL_NAMES

    @staticmethod
    def get(name: str, dim: int = DEFAULT_DIM) -> Kernel:
        """The kernel `name` of the registry (``\\kernel{name}``), normalised for `dim`."""
        if name not in _KERNELS:
            raise ValueError(f"unknown kernel {name!r}{_suggest(str(name))} "
                             f"(kernels: {', '.join(KERNEL_NAMES)})")
        support, W, F, L, paper = _KERNELS[name]
        return Kernel(name, _check_dim(dim), support, W, F, L, paper)

    # -- Mueller, Charypar & Gross (2003), support H = 2h ---------------------------------------
    @staticmethod
    def poly6(r, h, dim: int = DEFAULT_DIM):
        """Poly6, eq. (20): sigma (1 - (r/H)^2)^3, H = 2h (the muller2003 kernel's W)."""
        return SPHKernels.get("muller2003", dim).W(r, h)

    @staticmethod
    def spiky(r, h, dim: int = DEFAULT_DIM):
        """The Spiky kernel's value, eq. (21): sigma (1 - r/H)^3 (the C++ spiky_W)."""
        return _spiky_W(_distances(r), _check_h(h), _check_dim(dim))

    @staticmethod
    def spiky_gradient(r, h, dim: int = DEFAULT_DIM, vectors: bool = False):
        """The Spiky gradient (the muller2003 kernel's F): dW/dr of distances, or grad W of
        separation vectors (``vectors=True``)."""
        return SPHKernels.get("muller2003", dim).gradient(r, h, vectors=vectors)

    @staticmethod
    def viscosity(r, h, dim: int = DEFAULT_DIM):
        """The viscosity kernel's value, eq. (22) (the C++ viscosity_W; 2D and 1D worked out
        for the same properties, see Kernel_Muller2003.hpp). Singular at r = 0 in 2D and 3D."""
        return _viscosity_W(_distances(r), _check_h(h), _check_dim(dim))

    @staticmethod
    def viscosity_laplacian(r, h, dim: int = DEFAULT_DIM):
        """The viscosity kernel's Laplacian, c (1 - r/H) >= 0 (the muller2003 kernel's L)."""
        return SPHKernels.get("muller2003", dim).L(r, h)


def _by_name(kernel: str) -> None:
    """SPHKernels.<kernel>, <kernel>_gradient and <kernel>_laplacian for a registry kernel of
    the q = r/h family: its value, gradient and Laplacian (Kernel.W, .gradient, .L)."""
    def value(r, h, dim: int = SPHKernels.DEFAULT_DIM):
        return SPHKernels.get(kernel, dim).W(r, h)

    def gradient(r, h, dim: int = SPHKernels.DEFAULT_DIM, vectors: bool = False):
        return SPHKernels.get(kernel, dim).gradient(r, h, vectors=vectors)

    def laplacian(r, h, dim: int = SPHKernels.DEFAULT_DIM):
        return SPHKernels.get(kernel, dim).L(r, h)

    for suffix, f, what in (("", value, "value W"), ("_gradient", gradient, "gradient"),
                            ("_laplacian", laplacian, "Laplacian")):
        f.__name__ = f.__qualname__ = kernel + suffix
        f.__doc__ = f"The {what} of the registry kernel '{kernel}' (SPHKernels.get('{kernel}', dim))."
        setattr(SPHKernels, kernel + suffix, staticmethod(f))


for _kernel in ("cubic_spline", "quintic_spline", "wendland_c2", "wendland_c4"):
    _by_name(_kernel)
