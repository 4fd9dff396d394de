"""Particle shifting: once per step, after the integrator's step, the fluid particles move a little
down the gradient of their concentration, towards an even spacing. Optional: a scene without
`\\model{shifting}{...}` has none, and its solver holds no trace of it."""
from __future__ import annotations

from .registry import Derived, Field, Model, Param, Piece

# A parameter means the same in every model that has it (tests/python/test_models.py checks it).
_LIMIT = Param("shift_max", "", 0.1, "positive",
               "the largest shift in one step, in units of h (a guard of mdsl, not from the papers)")

MODELS = (
    Model(
        family="shifting", name="lind2012",
        title="Fickian shifting -D grad C with D = A h |v_i| dt (Skillen et al. 2013); free-surface "
              "particles (div r below 1.5 in 2D, 2.75 in 3D) stay",
        paper="S. J. Lind, R. Xu, P. K. Stansby & B. D. Rogers (2012), J. Comput. Phys. 231:1499-1523; "
              "D of A. Skillen, S. Lind, P. K. Stansby & B. D. Rogers (2013), Comput. Methods Appl. "
              "Mech. Engrg. 265:163-173",
        header="mdsl/models/Shifting_Lind2012.hpp",
        pieces=(Piece("shifting", "mdsl::ShiftingLind2012",
                      ("shift_coeff", "shift_limit", "shift_div_surface", "field_shift_grad_c",
                       "field_shift_div_r"), "shift"),),
        params=(Param("shift_a", "", 2.0, "positive",
                      "A of the diffusion coefficient D = A h |v| dt (Skillen et al.: 1 to 6)"),
                _LIMIT),
        derives=(
            Derived("shift_coeff", "real", "A h of D = A h |v| dt", ("shift_a", "smoothing_length"),
                    lambda e: e["shift_a"] * e["h"], cpp="shift_a * h"),
            Derived("shift_limit", "real", "the largest shift per step, shift_max h",
                    ("shift_max", "smoothing_length"), lambda e: e["shift_max"] * e["h"],
                    cpp="shift_max * h"),
            Derived("shift_div_surface", "real",
                    "div r below which a particle is at the free surface: 1.5 in 2D, 2.75 in 3D "
                    "(the thresholds DualSPHysics documents for its shifting)", (),
                    lambda e: 1.5 if e["dim"] == 2 else 2.75),
        ),
        fields=(Field("shift_grad_c", "dim"), Field("shift_div_r", "1")),
    ),
    Model(
        family="shifting", name="sun2017",
        title="delta+-SPH shifting -4 h U_max dt sum_j [1 + R (W_ij/W(dx))^n] grad W_ij V_j; free "
              "surface from the renormalisation matrix: not shifted at it, only along it within a "
              "kernel support of it",
        paper="P. N. Sun, A. Colagrossi, S. Marrone & A. M. Zhang (2017), Comput. Methods Appl. "
              "Mech. Engrg. 315:25-49, eq. (7); free surface of S. Marrone et al. (2010), J. Comput. "
              "Phys. 229:3652-3663",
        header="mdsl/models/Shifting_Sun2017.hpp",
        pieces=(Piece("shifting", "mdsl::ShiftingSun2017",
                      ("kernel", "dx", "h", "shift_r", "shift_n", "lambda_surface", "shift_limit", "field_shift_grad_c", "field_shift_lambda",
                       "field_shift_normal"), "shift"),),
        params=(Param("shift_r", "", 0.2, "nonnegative",
                      "R of the anti-clumping weight 1 + R (W_ij/W(dx))^n"),
                Param("shift_n", "", 4.0, "count", "its exponent n"),
                Param("lambda_surface", "", 0.55, "courant",
                      "smallest eigenvalue of the renormalisation matrix below which a particle is "
                      "at the free surface (not shifted; within its support: shifted along it only)"),
                _LIMIT),
        derives=(
            Derived("shift_limit", "real", "the largest shift per step, shift_max h",
                    ("shift_max", "smoothing_length"), lambda e: e["shift_max"] * e["h"],
                    cpp="shift_max * h"),
        ),
        fields=(Field("shift_grad_c", "dim"), Field("shift_lambda", "1"), Field("shift_normal", "dim")),
        pair_reads=("W",),
    ),
)
