// Wendland C2 smoothing kernel.
//
// H. Wendland, "Piecewise polynomial, positive definite and compactly supported radial functions
// of minimal degree", Adv. Comput. Math. 4 (1995) 389-396. Written with support radius 2h as in
// SPH practice (e.g. Dehnen & Aly, MNRAS 425 (2012) 1068, Table 1):
//
//     W(r, h) = alpha_D (1 - q/2)^4 (2q + 1),   q = r/h in [0, 2),   0 otherwise,
//     alpha_2 = 7 / (4 pi h^2),   alpha_3 = 21 / (16 pi h^3).
//
// The C2 function has a positive Fourier transform, so (unlike the cubic spline) it does not
// cause the pairing instability at large neighbour counts; it is the DualSPHysics default.
#pragma once

#include "mdsl/config.hpp"

namespace mdsl {

template <int Dim>
struct WendlandC2 {
    static_assert(Dim == 2 || Dim == 3, "WendlandC2 is normalised for 2D and 3D only");

    static constexpr const char* name = "wendland_c2";
    static constexpr int dim = Dim;

    // All constants are computed here, once, so that `constexpr WendlandC2<2> kernel{h};` in the
    // generated code leaves only multiplications in the pair loops.
    constexpr explicit WendlandC2(real smoothing_length)
        : h_(smoothing_length),
          inv_h_(real(1) / smoothing_length),
          alpha_(normalisation(smoothing_length)),
          // dW/dr = -5 alpha q (1 - q/2)^3 / h, so F = (dW/dr)/r = -5 alpha (1 - q/2)^3 / h^2:
          // the 1/r of the gradient cancels analytically and F is finite at r = 0.
          f_coef_(real(-5) * normalisation(smoothing_length) / (smoothing_length * smoothing_length)) {}

    constexpr real smoothing_length() const { return h_; }
    constexpr real support() const { return real(2) * h_; }

    // Kernel value; 0 for r >= 2h (the clamp makes t = 0 there, no branch).
    constexpr real W(real r) const {
        const real q = r * inv_h_;
        const real t = clamp0(real(1) - real(0.5) * q);
        const real t2 = t * t;
        return alpha_ * t2 * t2 * (real(2) * q + real(1));
    }

    // F(r) with grad_i W_ij = F(r_ij) (x_i - x_j); F <= 0, F(0) = -5 alpha / h^2.
    constexpr real F(real r) const {
        const real t = clamp0(real(1) - real(0.5) * r * inv_h_);
        return f_coef_ * t * t * t;
    }

private:
    static constexpr real pi = real(3.14159265358979323846264338327950288);

    static constexpr real normalisation(real h) {
        return Dim == 2 ? real(7) / (real(4) * pi * h * h)
                        : real(21) / (real(16) * pi * h * h * h);
    }
    // max(x, 0) as a select the compiler turns into maxsd/maxpd.
    static constexpr real clamp0(real x) { return x > real(0) ? x : real(0); }

    real h_, inv_h_, alpha_, f_coef_;
};

}  // namespace mdsl
