// Wendland C2 and C4 smoothing kernels.
//
// H. Wendland, "Piecewise polynomial, positive definite and compactly supported radial functions
// of minimal degree", Adv. Comput. Math. 4 (1995) 389-396. Written with support radius H = 2h as
// in SPH practice, following W. Dehnen and H. Aly, "Improving convergence in smoothed particle
// hydrodynamics simulations without pairing instability", MNRAS 425 (2012) 1068-1082, Table 1
// (s = r/H = q/2, q = r/h; 0 for s >= 1):
//
//   C2:  W = alpha (1 - s)^4 (1 + 4s),                alpha_2 = 7/(pi H^2),  alpha_3 = 21/(2 pi H^3)
//                                                      i.e. 7/(4 pi h^2), 21/(16 pi h^3)
//   C4:  W = alpha (1 - s)^6 (1 + 6s + 35/3 s^2),      alpha_2 = 9/(pi H^2),  alpha_3 = 495/(32 pi H^3)
//                                                      i.e. 9/(4 pi h^2), 495/(256 pi h^3)
//
// Both have a positive Fourier transform, so (unlike the B-splines) they do not cause the pairing
// instability at large neighbour counts; C2 is the DualSPHysics default, C4 is smoother (Dehnen &
// Aly recommend it for more neighbours) at a little more arithmetic per pair.
//
// Each kernel gives W(r), F(r) = W'(r)/r (grad_i W_ij = F r_ij) and the Laplacian
// L(r) = W''(r) + (D-1) W'(r)/r, all finite at r = 0 (the 1/r is divided out by hand below).
#pragma once

#include "mdsl/config.hpp"
#include "mdsl/lane_math.hpp"

namespace mdsl {

template <int Dim>
struct WendlandC2 : lanes::KernelOfLanes<WendlandC2<Dim>> {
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
    template <class T>
    MDSL_INLINE constexpr T W_of(const T& r) const {
        using lanes::lit;
        const T q = r * lit<T>(inv_h_);
        const T t = clamp0(T(1) - lit<T>(0.5) * q);
        const T t2 = t * t;
        return lit<T>(alpha_) * t2 * t2 * (T(2) * q + T(1));
    }

    // F(r) with grad_i W_ij = F(r_ij) (x_i - x_j); F <= 0, F(0) = -5 alpha / h^2.
    template <class T>
    MDSL_INLINE constexpr T F_of(const T& r) const {
        using lanes::lit;
        const T t = clamp0(T(1) - lit<T>(0.5) * r * lit<T>(inv_h_));
        return lit<T>(f_coef_) * t * t * t;
    }

    // L = W'' + (D-1) F. With t = 1 - q/2: W'' = -5 alpha/h^2 t^2 (1 - 2q), so
    // L = -5 alpha/h^2 t^2 (1 - 2q + (D-1) t); L(0) = D F(0).
    template <class T>
    MDSL_INLINE constexpr T L_of(const T& r) const {
        using lanes::lit;
        const T q = r * lit<T>(inv_h_);
        const T t = clamp0(T(1) - lit<T>(0.5) * q);
        return lit<T>(f_coef_) * t * t * (T(1) - T(2) * q + T(Dim - 1) * t);
    }

private:
    static constexpr real pi = real(3.14159265358979323846264338327950288);

    static constexpr real normalisation(real h) {
        return Dim == 2 ? real(7) / (real(4) * pi * h * h)
                        : real(21) / (real(16) * pi * h * h * h);
    }
    // max(x, 0) as a select the compiler turns into maxsd/maxpd (per lane in SIMD lanes).
    template <class T>
    MDSL_INLINE static constexpr T clamp0(const T& x) {
        return lanes::max(x, T(0));
    }

    real h_, inv_h_, alpha_, f_coef_;
};

template <int Dim>
struct WendlandC4 : lanes::KernelOfLanes<WendlandC4<Dim>> {
    static_assert(Dim == 2 || Dim == 3, "WendlandC4 is normalised for 2D and 3D only");

    static constexpr const char* name = "wendland_c4";
    static constexpr int dim = Dim;

    constexpr explicit WendlandC4(real smoothing_length)
        : h_(smoothing_length),
          inv_h_(real(1) / smoothing_length),
          alpha_(normalisation(smoothing_length)),
          // In s: dW/ds = -56/3 alpha s (1 - s)^5 (1 + 5s), so F = (dW/ds)/(s H^2)
          // = -14/3 alpha/h^2 t^5 (1 + 5q/2) with t = 1 - q/2.
          f_coef_(real(-14) * normalisation(smoothing_length) /
                  (real(3) * smoothing_length * smoothing_length)) {}

    constexpr real smoothing_length() const { return h_; }
    constexpr real support() const { return real(2) * h_; }

    // W = alpha t^6 (1 + 3q + 35/12 q^2), t = max(1 - q/2, 0).
    template <class T>
    MDSL_INLINE constexpr T W_of(const T& r) const {
        using lanes::lit;
        const T q = r * lit<T>(inv_h_);
        const T t = clamp0(T(1) - lit<T>(0.5) * q);
        const T t2 = t * t;
        return lit<T>(alpha_) * t2 * t2 * t2 * (T(1) + T(3) * q + lit<T>(real(35) / real(12)) * q * q);
    }

    // F <= 0, F(0) = -14/3 alpha/h^2 (its largest magnitude: (1-s)^5 (1+5s) decreases).
    template <class T>
    MDSL_INLINE constexpr T F_of(const T& r) const {
        using lanes::lit;
        const T q = r * lit<T>(inv_h_);
        const T t = clamp0(T(1) - lit<T>(0.5) * q);
        const T t2 = t * t;
        return lit<T>(f_coef_) * t2 * t2 * t * (T(1) + lit<T>(2.5) * q);
    }

    // In s: d2W/ds2 = -56/3 alpha (1 - s)^4 (1 + 4s - 35 s^2), so
    // L = -14/3 alpha/h^2 t^4 (1 + 2q - 35/4 q^2 + (D-1) t (1 + 5q/2)).
    template <class T>
    MDSL_INLINE constexpr T L_of(const T& r) const {
        using lanes::lit;
        const T q = r * lit<T>(inv_h_);
        const T t = clamp0(T(1) - lit<T>(0.5) * q);
        const T t2 = t * t;
        return lit<T>(f_coef_) * t2 * t2 *
               (T(1) + T(2) * q - lit<T>(8.75) * q * q + T(Dim - 1) * t * (T(1) + lit<T>(2.5) * q));
    }

private:
    static constexpr real pi = real(3.14159265358979323846264338327950288);

    static constexpr real normalisation(real h) {
        return Dim == 2 ? real(9) / (real(4) * pi * h * h)
                        : real(495) / (real(256) * pi * h * h * h);
    }
    template <class T>
    MDSL_INLINE static constexpr T clamp0(const T& x) {
        return lanes::max(x, T(0));
    }

    real h_, inv_h_, alpha_, f_coef_;
};

}  // namespace mdsl
