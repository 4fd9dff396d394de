// Smoothing kernels, in the dimension they are used in: unit integral, zero gradient integral,
// first moment of the gradient = -identity, non-negative, compact support of radius 2h, and
// F(r) = (dW/dr)/r consistent with a finite difference of W (after SPlisHSPlasH's KernelTests).
#include <catch2/catch.hpp>

#include <array>
#include <cmath>

#include "mdsl/models/Kernel_MonaghanLattanzio1985.hpp"
#include "mdsl/models/Kernel_Wendland1995.hpp"
#include "test_support.hpp"

using mdsl::real;
using mdsl_test::real_is_float;

namespace {

constexpr double pi = 3.14159265358979323846;

// The generated code declares kernels like this; it must stay a constant expression.
constexpr mdsl::WendlandC2<2> generated_style_kernel{real(0.0261)};
static_assert(generated_style_kernel.support() == real(2) * real(0.0261), "support is 2h");
static_assert(generated_style_kernel.W(generated_style_kernel.support()) == 0, "W vanishes at 2h");
static_assert(mdsl::CubicSpline<3>{real(0.1)}.F(real(0.3)) == 0, "F vanishes past 2h");

// 8-point Gauss-Legendre on [a, b]: exact for polynomials up to degree 15.
template <class F>
double gauss_legendre(F f, double a, double b) {
    static const double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
    static const double w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
    const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
    double sum = 0;
    for (int k = 0; k < 4; ++k) sum += w[k] * (f(mid - half * x[k]) + f(mid + half * x[k]));
    return half * sum;
}

struct Moments {
    double integral = 0;
    std::array<double, 3> grad{};           // integral of grad W
    std::array<std::array<double, 3>, 3> xgrad{};  // integral of x_a d_b W
};

// Midpoint-rule moments over a Cartesian lattice of spacing h/per_h covering the support. The
// lattice is offset from the kernel centre by an irrational fraction of a cell, so it is not
// symmetric about the centre and odd moments do not cancel by construction: a wrong F would
// show up in the gradient integrals.
template <class K>
Moments lattice_moments(const K& kernel, int per_h) {
    constexpr int Dim = K::dim;
    const double h = double(kernel.smoothing_length());
    const double dx = h / per_h;
    const double shift[3] = {0.318309886, 0.141421356, 0.271828182};
    const int cells = 4 * per_h + 2;
    double dv = 1;
    for (int d = 0; d < Dim; ++d) dv *= dx;
    Moments m;
    std::array<int, 3> i{};
    const int nz = Dim == 3 ? cells : 1;
    for (i[2] = 0; i[2] < nz; ++i[2])
        for (i[1] = 0; i[1] < cells; ++i[1])
            for (i[0] = 0; i[0] < cells; ++i[0]) {
                double x[3] = {0, 0, 0};
                double r2 = 0;
                for (int d = 0; d < Dim; ++d) {
                    x[d] = -2 * h - dx + (i[d] + shift[d]) * dx;
                    r2 += x[d] * x[d];
                }
                const real r = real(std::sqrt(r2));
                const double w = double(kernel.W(r)), f = double(kernel.F(r));
                m.integral += w * dv;
                for (int a = 0; a < Dim; ++a) {
                    m.grad[a] += f * x[a] * dv;
                    for (int b = 0; b < Dim; ++b) m.xgrad[a][b] += x[a] * f * x[b] * dv;
                }
            }
    return m;
}

}  // namespace

TEMPLATE_TEST_CASE("kernel normalisation: radial integral is 1", "[kernel]", mdsl::WendlandC2<2>,
                   mdsl::WendlandC2<3>, mdsl::CubicSpline<2>, mdsl::CubicSpline<3>) {
    constexpr int Dim = TestType::dim;
    for (const double h : {0.0261, 1.0, 3.7}) {
        const TestType kernel(static_cast<real>(h));
        // W(r) r^(D-1) is a polynomial of degree <= 7 on [0,h] and on [h,2h] (the cubic spline's
        // breakpoint), so Gauss-Legendre is exact and only rounding remains: 1e-12 in double; in
        // float the kernel values carry ~1e-7 relative error.
        const double surface = Dim == 2 ? 2 * pi : 4 * pi;
        auto integrand = [&](double r) { return double(kernel.W(real(r))) * surface * std::pow(r, Dim - 1); };
        const double hh = double(kernel.smoothing_length());
        const double integral = gauss_legendre(integrand, 0, hh) + gauss_legendre(integrand, hh, 2 * hh);
        CHECK(integral == Approx(1.0).margin(real_is_float ? 1e-6 : 1e-12));
    }
}

TEMPLATE_TEST_CASE("kernel moments on a lattice: 1, zero gradient, -identity", "[kernel]", mdsl::WendlandC2<2>,
                   mdsl::WendlandC2<3>, mdsl::CubicSpline<2>, mdsl::CubicSpline<3>) {
    constexpr int Dim = TestType::dim;
    const double h = 0.05;
    const TestType kernel(static_cast<real>(h));
    // Spacing h/40 in 2D, h/20 in 3D. Measured errors of all three moments, all four kernels:
    // <= 6e-8 in double (they fall ~10x per halving of the spacing, set by the kernels' jumps in
    // the third derivative) and <= 2e-7 in float (rounding of the kernel values). 1e-6 is above
    // both and still catches a wrong constant or gradient factor by orders of magnitude.
    const Moments m = lattice_moments(kernel, Dim == 2 ? 40 : 20);
    const double tol = 1e-6;
    CHECK(m.integral == Approx(1.0).margin(tol));
    for (int a = 0; a < Dim; ++a) {
        // The gradient integral has units 1/length; compare it against 1/h.
        CHECK(m.grad[a] * h == Approx(0.0).margin(tol));
        for (int b = 0; b < Dim; ++b) CHECK(m.xgrad[a][b] == Approx(a == b ? -1.0 : 0.0).margin(tol));
    }
}

TEMPLATE_TEST_CASE("kernel is non-negative, decreasing and compactly supported", "[kernel]", mdsl::WendlandC2<2>,
                   mdsl::WendlandC2<3>, mdsl::CubicSpline<2>, mdsl::CubicSpline<3>) {
    const real h = real(0.02);
    const TestType kernel(h);
    REQUIRE(kernel.support() == real(2) * h);
    real previous = kernel.W(0);
    for (int k = 0; k <= 3000; ++k) {
        const real r = real(3) * h * real(k) / real(3000);
        const real w = kernel.W(r);
        CHECK(w >= 0);
        CHECK(kernel.F(r) <= 0);  // W decreases monotonically
        CHECK(w <= previous);
        previous = w;
        if (r >= kernel.support()) {
            CHECK(w == 0);
            CHECK(kernel.F(r) == 0);
        } else if (r < real(0.999) * kernel.support()) {  // q may round to 2 just below 2h
            CHECK(w > 0);
        }
    }
    CHECK(kernel.W(real(2.0000001) * h) == 0);
    CHECK(kernel.F(real(1e6) * h) == 0);
}

TEMPLATE_TEST_CASE("kernel F(r) r matches a finite difference of W", "[kernel]", mdsl::WendlandC2<2>,
                   mdsl::WendlandC2<3>, mdsl::CubicSpline<2>, mdsl::CubicSpline<3>) {
    const double h = 0.1;
    const TestType kernel(static_cast<real>(h));
    // Central difference: truncation ~eps^2 W'''/6, rounding ~(machine eps) W/eps. In double
    // eps = 1e-5 h makes both < 1e-9 of max|dW/dr|; float needs eps = 1e-2 h, and both terms
    // stay < 1e-4 of max|dW/dr|. The tolerances are 10x those bounds.
    const double eps = (real_is_float ? 1e-2 : 1e-5) * h;
    const double tol = real_is_float ? 1e-3 : 1e-8;
    double max_slope = 0;
    for (int k = 1; k < 400; ++k)
        max_slope = std::max(max_slope, std::abs(double(kernel.F(real(k * 2 * h / 400))) * (k * 2 * h / 400)));
    for (int k = 1; k < 400; ++k) {
        const double r = (k + 0.37) * 2 * h / 400;  // off the breakpoints
        if (r + eps >= 2 * h) continue;
        const double fd = (double(kernel.W(real(r + eps))) - double(kernel.W(real(r - eps)))) / (2 * eps);
        CHECK(double(kernel.F(real(r))) * r == Approx(fd).margin(tol * max_slope));
    }
}

TEST_CASE("kernel constants and the r -> 0 limit of F", "[kernel]") {
    const double h = 0.03;
    const double rel = real_is_float ? 1e-6 : 1e-14;
    const mdsl::WendlandC2<2> w2(static_cast<real>(h));
    const mdsl::WendlandC2<3> w3(static_cast<real>(h));
    const mdsl::CubicSpline<2> c2(static_cast<real>(h));
    const mdsl::CubicSpline<3> c3(static_cast<real>(h));
    const double a2 = 7 / (4 * pi * h * h), a3 = 21 / (16 * pi * h * h * h);
    const double s2 = 10 / (7 * pi * h * h), s3 = 1 / (pi * h * h * h);
    CHECK(double(w2.W(0)) == Approx(a2).epsilon(rel));
    CHECK(double(w3.W(0)) == Approx(a3).epsilon(rel));
    CHECK(double(c2.W(0)) == Approx(s2).epsilon(rel));
    CHECK(double(c3.W(0)) == Approx(s3).epsilon(rel));
    // F(0) is the analytic limit, finite, and continuous with F at small r.
    CHECK(double(w2.F(0)) == Approx(-5 * a2 / (h * h)).epsilon(rel));
    CHECK(double(c3.F(0)) == Approx(-3 * s3 / (h * h)).epsilon(rel));
    CHECK(std::isfinite(double(c2.F(0))));
    CHECK(double(c2.F(real(1e-6 * h))) == Approx(double(c2.F(0))).epsilon(1e-5));
    CHECK(double(w3.F(real(1e-6 * h))) == Approx(double(w3.F(0))).epsilon(1e-5));
    // Continuity of the cubic spline's F across its breakpoint q = 1.
    CHECK(double(c2.F(real(h * (1 - 1e-7)))) == Approx(double(c2.F(real(h * (1 + 1e-7))))).epsilon(1e-5));
    CHECK(std::string(mdsl::WendlandC2<2>::name) == "wendland_c2");
    CHECK(std::string(mdsl::CubicSpline<3>::name) == "cubic_spline");
}
