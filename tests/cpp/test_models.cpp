// The pair terms of the governing equations, checked as the continuum operators they approximate,
// on a regular 2D lattice around one particle (no boundary: the kernel support is full).
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <tuple>
#include <vector>

#include "mdsl/models/ArtificialViscosity_Monaghan1992.hpp"
#include "mdsl/models/Continuity_Monaghan1992.hpp"
#include "mdsl/models/Pressure_Monaghan1992.hpp"
#include "mdsl/models/Shifting_Sun2017.hpp"
#include "mdsl/models/DensityDiffusion_Molteni2009.hpp"
#include "mdsl/models/PairApproach_Monaghan1992.hpp"
#include "mdsl/models/Kernel_Wendland1995.hpp"
#include "mdsl/models/Viscosity_DalrympleRogers2006.hpp"
#include "mdsl/models/Viscosity_Morris1997.hpp"
#include "mdsl/models/Viscosity_Muller2003.hpp"
#include "mdsl/models/Kernel_MonaghanLattanzio1985.hpp"
#include "mdsl/models/Kernel_Morris1997.hpp"
#include "mdsl/models/Kernel_Muller2003.hpp"
#include "test_support.hpp"

using mdsl::real;

namespace {

constexpr double dx = 0.01;
constexpr double h = 1.3 * dx;

// Sum over the lattice neighbours j of particle i at the origin of f(rx, ry, r2, F).
double lattice_sum(const std::function<double(double, double, double, double)>& f) {
    const mdsl::WendlandC2<2> kernel{real(h)};
    double sum = 0;
    const int m = int(std::ceil(2 * h / dx)) + 1;
    for (int a = -m; a <= m; ++a)
        for (int b = -m; b <= m; ++b) {
            if (a == 0 && b == 0) continue;
            const double rx = -a * dx, ry = -b * dx;  // r_ij = r_i - r_j with r_i = 0
            const double r2 = rx * rx + ry * ry;
            if (r2 >= 4 * h * h) continue;
            sum += f(rx, ry, r2, double(kernel.F(real(std::sqrt(r2)))));
        }
    return sum;
}

}  // namespace

TEST_CASE("Morris (1997) viscosity approximates nu times the Laplacian of v", "[models]") {
    const double rho0 = 1000, mu = 1e-3, mass = rho0 * dx * dx, eta2 = 0.01 * h * h;
    const mdsl::LaminarViscosityMorris1997 visc{real(mu), real(eta2)};
    // u(x, y) = y^2: nu * d2u/dy2 = 2 mu / rho0.
    const double acc = lattice_sum([&](double, double ry, double r2, double F) {
        const double uj = ry * ry;  // y_j = -ry, u_j = y_j^2; u_i = 0
        return double(visc.factor(real(mass), real(F), real(r2), real(1 / rho0), real(1 / rho0))) * (0 - uj);
    });
    // Discretisation error on a lattice at h = 1.3 dx is a few percent (eta^2 and the lattice sum).
    CHECK(acc == Approx(2 * mu / rho0).epsilon(0.05));
    // A linear shear flow u = y has no viscous acceleration.
    const double shear = lattice_sum([&](double, double ry, double r2, double F) {
        return double(visc.factor(real(mass), real(F), real(r2), real(1 / rho0), real(1 / rho0))) * (0 - (-ry));
    });
    CHECK(std::abs(shear) < 1e-12);
}

// The viscous acceleration of particle i at the origin of a full lattice of spacing `spacing`
// (h = h_over_dx spacing) for the velocity field u(x): sum_j of the Laplacian term.
template <class Kernel>
double laplacian_viscosity_sum(double h_over_dx, double mu, double rho0,
                               const std::function<double(const std::array<double, 3>&)>& u) {
    constexpr int Dim = Kernel::dim;
    const double spacing = 0.01, hh = h_over_dx * spacing;
    const Kernel kernel{real(hh)};
    const mdsl::LaplacianViscosityMuller2003 visc{real(mu)};
    double mass = rho0;
    for (int d = 0; d < Dim; ++d) mass *= spacing;
    const double support = double(kernel.support());
    const int m = int(std::ceil(support / spacing)) + 1;
    const double ui = u({0, 0, 0});
    double sum = 0;
    std::array<int, 3> a{};
    const int mz = Dim == 3 ? m : 0;
    for (a[2] = -mz; a[2] <= mz; ++a[2])
        for (a[1] = -m; a[1] <= m; ++a[1])
            for (a[0] = -m; a[0] <= m; ++a[0]) {
                std::array<double, 3> xj{};
                double r2 = 0;
                for (int d = 0; d < Dim; ++d) xj[d] = a[d] * spacing, r2 += xj[d] * xj[d];
                if (r2 >= support * support) continue;
                const real L = kernel.L(real(std::sqrt(r2)));
                // v_ij = u_i - u_j
                sum += double(visc.factor(real(mass), L, real(1 / rho0), real(1 / rho0))) * (ui - u(xj));
            }
    return sum;
}

using LaplacianKernels = std::tuple<mdsl::WendlandC2<2>, mdsl::WendlandC2<3>, mdsl::WendlandC4<2>,
                                    mdsl::WendlandC4<3>, mdsl::CubicSpline<2>, mdsl::CubicSpline<3>,
                                    mdsl::QuinticSpline<2>, mdsl::QuinticSpline<3>, mdsl::MullerKernels<2>,
                                    mdsl::MullerKernels<3>>;

TEMPLATE_LIST_TEST_CASE("Mueller (2003) Laplacian viscosity approximates nu times the Laplacian of v",
                        "[models]", LaplacianKernels) {
    const double rho0 = 1000, mu = 1e-3;
    // u = y^2: nu d2u/dy2 = 2 mu / rho0. The lattice error of sum_j V_j y_j^2 L_ij / 2 (which
    // should be 1) measured: at h = 3 dx within 0.5 % for every kernel; at the solver's
    // h = 1.3 dx within 17 % (the cubic spline in 3D; Wendland C4 and the quintic within 1 %).
    const auto quadratic = [](const std::array<double, 3>& x) { return x[1] * x[1]; };
    CHECK(laplacian_viscosity_sum<TestType>(3.0, mu, rho0, quadratic) == Approx(2 * mu / rho0).epsilon(0.01));
    CHECK(laplacian_viscosity_sum<TestType>(1.3, mu, rho0, quadratic) == Approx(2 * mu / rho0).epsilon(0.2));
    // A uniform flow and a linear shear flow u = y have no viscous acceleration.
    const auto constant = [](const std::array<double, 3>&) { return 0.7; };
    const auto linear = [](const std::array<double, 3>& x) { return x[1]; };
    const double uniform = laplacian_viscosity_sum<TestType>(1.3, mu, rho0, constant);
    const double shear = laplacian_viscosity_sum<TestType>(1.3, mu, rho0, linear);
    const double tiny = (mdsl_test::real_is_float ? 1e-6 : 1e-12) * 2 * mu / rho0;
    CHECK(std::abs(uniform) < tiny);
    CHECK(std::abs(shear) < tiny);
}

TEST_CASE("Molteni & Colagrossi (2009) diffusion approximates delta h c0 times the Laplacian of rho",
          "[models]") {
    const double rho0 = 1000, c0 = 40, delta = 0.1, eta2 = 0.01 * h * h;
    const double coeff = 2 * delta * h * c0, volume = dx * dx;
    const mdsl::DensityDiffusionMolteni2009 diffusion{real(coeff), real(eta2)};
    const double k = 50;  // rho = rho0 + k x^2: Laplacian 2k
    const double rate = lattice_sum([&](double rx, double, double r2, double F) {
        const double rho_j = rho0 + k * rx * rx;
        return double(diffusion.rate(real(real(rho_j) - real(rho0)), real(volume), real(F), real(r2)));
    });
    CHECK(rate == Approx(delta * h * c0 * 2 * k).epsilon(0.05));
    // A linear density field (a hydrostatic column, far from its surface) is left alone.
    const double linear = lattice_sum([&](double, double ry, double r2, double F) {
        return double(diffusion.rate(real(real(rho0 - 3 * ry) - real(rho0)), real(volume), real(F), real(r2)));
    });
    CHECK(std::abs(linear) < 1e-9);
    // Sign: a denser neighbour raises rho_i.
    CHECK(diffusion.rate(real(1), real(volume), real(-1), real(dx * dx)) > 0);
}

TEST_CASE("Monaghan (1992) mu_ij: the pair approach rate the solver's pair loop computes", "[models]") {
    // The generated rates stage calls exactly this function (tests/python/test_golden.py checks
    // that it does), once per pair, for the time step and for Pi_ij.
    const double eta2 = 0.01 * h * h;
    const mdsl::PairApproachMonaghan1992 approach{real(h), real(eta2)};
    const double r2 = dx * dx;
    // mu = h v.r / (r^2 + eta^2), to round-off.
    CHECK(double(approach.mu(real(-0.5 * dx), real(r2))) == Approx(h * (-0.5 * dx) / (r2 + eta2)).epsilon(1e-12));
    CHECK(approach.mu(real(-0.5 * dx), real(r2)) < 0);  // approaching pairs are negative ...
    CHECK(approach.mu(real(+0.5 * dx), real(r2)) > 0);  // ... receding ones positive
    CHECK(approach.mu(real(0), real(r2)) == 0);         // sliding past each other: no approach
    // Finite for coincident particles (the softening), and bounded by 5 |v_ij| (r/(r^2 + eta^2)
    // peaks at r = eta = 0.1 h): the bound docs/design.md uses to justify the time-step guard.
    CHECK(approach.mu(real(0), real(0)) == 0);
    const double speed = 3.0;
    double largest = 0;
    for (int k = 1; k <= 400; ++k) {
        const double r = 2 * h * k / 400;  // along the line of centres: v.r = -speed r
        largest = std::max(largest, std::abs(double(approach.mu(real(-speed * r), real(r * r)))));
    }
    CHECK(largest <= 5 * speed * (1 + 1e-12));
    CHECK(largest >= 4.9 * speed);
}

TEST_CASE("Monaghan (1992) artificial viscosity acts only on approaching pairs", "[models]") {
    const double eta2 = 0.01 * h * h;
    const mdsl::PairApproachMonaghan1992 approach{real(h), real(eta2)};
    const mdsl::ArtificialViscosityMonaghan1992 av{real(0.1)};
    const real r2 = real(dx * dx);
    CHECK(av.pi(approach.mu(real(+0.5 * dx), r2), real(40), real(1000)) == 0);  // receding
    const real approaching = av.pi(approach.mu(real(-0.5 * dx), r2), real(40), real(1000));
    CHECK(approaching > 0);                                                     // a repulsive pressure
    // Pi = -alpha c mu / rho with mu = h v.r / (r^2 + eta^2).
    const double mu = h * (-0.5 * dx) / (dx * dx + eta2);
    CHECK(double(approaching) == Approx(-0.1 * 40 * mu / 1000).epsilon(1e-5));
}

// The pair interface: each model's pair() adds what its scalar formula (tested above) gives, to the
// right accumulator, and nothing else.
TEST_CASE("models' pair terms add their formulas through the pair context", "[models]") {
    mdsl::Pair<2> p{};
    p.rij = {real(0.004), real(-0.003)};
    p.vij = {real(-0.2), real(0.5)};
    p.r2 = real(0.004 * 0.004 + 0.003 * 0.003);
    p.r = std::sqrt(p.r2);
    p.F = real(-1234.5);
    p.vdotr = p.vij[0] * p.rij[0] + p.vij[1] * p.rij[1];
    const real eta2 = real(0.01 * h * h);
    p.mu = mdsl::PairApproachMonaghan1992{real(h), eta2}.mu(p.vdotr, p.r2);
    p.fluid_j = true;
    p.rho_i = real(1002), p.rho_j = real(998);
    p.rho_ji = p.rho_j - p.rho_i;
    p.inv_rho_i = real(1) / p.rho_i, p.inv_rho_j = real(1) / p.rho_j;
    p.p_rho2_i = real(0.3), p.p_rho2_j = real(0.2);
    p.c_i = real(40), p.c_j = real(41);
    p.m_j = real(0.1);
    const double tol = mdsl_test::real_is_float ? 1e-5 : 1e-12;

    mdsl::Rates<2> r;
    mdsl::ContinuityMonaghan1992{}.pair(p, r);
    CHECK(double(r.drho) == Approx(double(p.m_j * p.F * p.vdotr)).epsilon(tol));
    CHECK(r.acc[0] == 0);

    const mdsl::DensityDiffusionMolteni2009 diffusion{real(0.5), eta2};
    mdsl::Rates<2> d;
    diffusion.pair(p, d);
    CHECK(double(d.drho) == Approx(double(diffusion.rate(p.rho_ji, p.m_j * p.inv_rho_j, p.F, p.r2))).epsilon(tol));
    p.fluid_j = false;  // a wall neighbour: no diffusion
    mdsl::Rates<2> w;
    diffusion.pair(p, w);
    CHECK(w.drho == 0);
    p.fluid_j = true;

    mdsl::Rates<2> pr;
    mdsl::PressureGradientMonaghan1992{}.pair(p, pr);
    for (int d2 = 0; d2 < 2; ++d2)
        CHECK(double(pr.acc[d2]) == Approx(double(-p.m_j * (p.p_rho2_i + p.p_rho2_j) * p.F * p.rij[d2])).epsilon(tol));
    CHECK(pr.drho == 0);

    const mdsl::ArtificialViscosityMonaghan1992 av{real(0.05)};
    mdsl::Rates<2> a;
    av.pair(p, a);
    const real pi = av.pi(p.mu, real(0.5) * (p.c_i + p.c_j), real(0.5) * (p.rho_i + p.rho_j));
    REQUIRE(p.mu < 0);  // the pair approaches, so Pi is not zero
    for (int d2 = 0; d2 < 2; ++d2) CHECK(double(a.acc[d2]) == Approx(double(-p.m_j * pi * p.F * p.rij[d2])).epsilon(tol));

    const mdsl::LaminarViscosityMorris1997 visc{real(1e-3), eta2};
    mdsl::Rates<2> v;
    visc.pair(p, v);
    const real s = visc.factor(p.m_j, p.F, p.r2, p.inv_rho_i, p.inv_rho_j);
    for (int d2 = 0; d2 < 2; ++d2) CHECK(double(v.acc[d2]) == Approx(double(s * p.vij[d2])).epsilon(tol));

    // Laplacian viscosity: s = -mu m_j L / (rho_i rho_j), from the pair's L.
    p.L = real(5.0e6);
    const mdsl::LaplacianViscosityMuller2003 lap{real(1e-3)};
    mdsl::Rates<2> l;
    lap.pair(p, l);
    const double sl = -1e-3 * double(p.m_j) * 5.0e6 / (double(p.rho_i) * double(p.rho_j));
    for (int d2 = 0; d2 < 2; ++d2) CHECK(double(l.acc[d2]) == Approx(sl * double(p.vij[d2])).epsilon(tol));
    CHECK(l.drho == 0);
}

// --- Sub-particle-scale turbulence (Dalrymple & Rogers 2006) ----------------------------------------

namespace {

// The lattice around particle 0 at the origin (itself first), within the support, with the pair
// context of (0, j) for a velocity field v(x) = A x and density rho0: what the sweep hands the
// model's gather and pair functions.
struct Lattice {
    std::vector<mdsl::Pair<2>> pairs;
    std::vector<std::array<double, 2>> x;  // positions x_j
};

Lattice lattice_pairs(const double (&A)[2][2], double rho0) {
    const mdsl::WendlandC2<2> kernel{real(h)};
    Lattice out;
    const int m = int(std::ceil(2 * h / dx)) + 1;
    for (int pass = 0; pass < 2; ++pass)  // the particle itself first (the sweep visits it too)
        for (int a = -m; a <= m; ++a)
            for (int b = -m; b <= m; ++b) {
                if ((a == 0 && b == 0) != (pass == 0)) continue;
                const double xj = a * dx, yj = b * dx, r2 = xj * xj + yj * yj;
                if (r2 >= 4 * h * h) continue;
                mdsl::Pair<2> p{};
                p.i = 0;
                p.j = std::uint32_t(out.pairs.size());
                p.rij = {real(-xj), real(-yj)};
                // v_i = A 0 = 0, so v_ij = -v_j = -A x_j.
                p.vij = {real(-(A[0][0] * xj + A[0][1] * yj)), real(-(A[1][0] * xj + A[1][1] * yj))};
                p.r2 = real(r2);
                p.r = std::sqrt(p.r2);
                p.F = kernel.F(p.r);
                p.fluid_j = true;
                p.rho_i = p.rho_j = real(rho0);
                p.rho_ji = 0;
                p.inv_rho_i = p.inv_rho_j = real(1 / rho0);
                p.m_j = real(rho0 * dx * dx);
                out.pairs.push_back(p);
                out.x.push_back({xj, yj});
            }
    return out;
}

}  // namespace

TEST_CASE("SPS stress (Dalrymple & Rogers 2006) of a given velocity gradient, against float64 values",
          "[models]") {
    // tau/rho = nu_t (2S - 2/3 tr(S) delta) - 2/3 C_I dx^2 |S|^2 delta, nu_t = (C_s dx)^2 |S|, over rho:
    // the values worked in float64 Python for this gradient, rho = 1010, C_s = 0.12, C_I = 0.0066,
    // dx = 0.01 (|S| = 2.7739863013360395, nu_t = 3.9945402739238964e-06).
    const double Cs = 0.12, CI = 0.0066, spacing = 0.01;
    const mdsl::SubParticleScaleDalrympleRogers2006 sps{real(Cs * Cs * spacing * spacing),
                                                        real(2.0 / 3.0 * CI * spacing * spacing), 0};
    const std::array<real, 9> grad = {real(0.3), real(1.2), real(-0.5), real(0.4), real(-0.1),
                                      real(0.9), real(2.0), real(0.7), real(0.25)};
    const double expected[9] = {-2.1657801166562676e-09, 6.327984592354688e-09, 5.93248555533252e-09,
                                6.327984592354688e-09,  -5.329772412833611e-09, 6.327984592354688e-09,
                                5.93248555533252e-09,   6.327984592354688e-09,  -2.561279153678435e-09};
    std::array<real, 9> tau{};
    sps.stress<3>(grad, real(1 / 1010.0), tau);
    for (int k = 0; k < 9; ++k) CHECK(double(tau[std::size_t(k)]) == Approx(expected[k]).epsilon(1e-5));
    // At rest (or in a rigid rotation) there is no strain and no stress.
    const std::array<real, 9> rotation = {0, real(1), 0, real(-1), 0, 0, 0, 0, 0};
    sps.stress<3>(rotation, real(1e-3), tau);
    for (const real t : tau) CHECK(t == 0);
}

TEST_CASE("SPS: the gather sweep's strain rate of a linear shear flow gives the analytic stress",
          "[models]") {
    // u = (g y, 0): S_xy = g/2, |S| = g, nu_t = (C_s dx)^2 g, tau_xy/rho = nu_t g,
    // tau_xx/rho = tau_yy/rho = -2/3 C_I dx^2 g^2; the fields hold these over rho (tau/rho^2).
    const double g = 3.0, rho0 = 1000, Cs = 0.12, CI = 0.0066;
    const double A[2][2] = {{0, g}, {0, 0}};
    const Lattice lat = lattice_pairs(A, rho0);
    const mdsl::SubParticleScaleDalrympleRogers2006 sps{real(Cs * Cs * dx * dx), real(2.0 / 3.0 * CI * dx * dx), 1};
    mdsl::SubParticleScaleDalrympleRogers2006::Gather<2> state{};
    for (const auto& p : lat.pairs) sps.gather(p, state);
    // The lattice's second moment M = sum_j V_j F r r^T is -0.974 I at h = 1.3 dx (-I in the
    // continuum): the gradient of a linear field comes out as -A M, to round-off.
    double M = 0;
    for (const auto& p : lat.pairs) M += dx * dx * double(p.F) * double(p.rij[1]) * double(p.rij[1]);
    CHECK(M == Approx(-0.9739214821433774).epsilon(1e-9));
    const double eps = mdsl_test::real_is_float ? 1e-5 : 1e-11;
    CHECK(double(state.grad[1]) == Approx(-g * M).epsilon(eps));
    CHECK(std::abs(double(state.grad[0])) < 1e-12 * g);
    CHECK(std::abs(double(state.grad[2])) < 1e-12 * g);
    CHECK(std::abs(double(state.grad[3])) < 1e-12 * g);
    CHECK(double(state.inv_rho) == Approx(1 / rho0));
    // finish() writes tau/rho^2 into the fields from `field` on (here 1: field 0 is another model's).
    std::vector<std::vector<real>> storage(5, std::vector<real>(lat.pairs.size(), real(-7)));
    std::vector<real*> fields;
    for (auto& f : storage) fields.push_back(f.data());
    sps.finish(state, 0, fields.data());
    const double shear = -g * M;  // the lattice's g
    const double nu_t = Cs * Cs * dx * dx * shear;
    CHECK(double(storage[1][0]) == Approx(-2.0 / 3.0 * CI * dx * dx * shear * shear / rho0).epsilon(eps));
    CHECK(double(storage[2][0]) == Approx(nu_t * shear / rho0).epsilon(eps));
    CHECK(double(storage[3][0]) == Approx(nu_t * shear / rho0).epsilon(eps));
    CHECK(double(storage[4][0]) == Approx(double(storage[1][0])).epsilon(eps));
    CHECK(storage[0][0] == real(-7));  // not its field
    CHECK(storage[1][1] == real(-7));  // nor another particle's
    // ... and within 6% of the continuum value (nu_t g = 1.3e-5 m^2/s^2 here; the lattice's
    // gradient is 2.6% low, and tau_xy goes with its square).
    CHECK(double(storage[2][0]) * rho0 == Approx(Cs * Cs * dx * dx * g * g).epsilon(0.06));
}

TEST_CASE("SPS: the pair term is the divergence of the stress, and walls carry none", "[models]") {
    // tau/rho^2 = T(x) with T_xy = T_yx = k y (+ a constant that a full support cancels):
    // dv/dt = (1/rho) div tau = rho div T = (rho k, 0), times the lattice's 0.974.
    const double rho0 = 1000, k = 2e-6, T0 = 5e-7;
    const double A[2][2] = {{0, 0}, {0, 0}};
    const Lattice lat = lattice_pairs(A, rho0);
    const std::size_t n = lat.pairs.size();
    std::vector<std::vector<real>> storage(4, std::vector<real>(n));
    for (std::size_t j = 0; j < n; ++j) {
        storage[0][j] = storage[3][j] = real(T0);
        storage[1][j] = storage[2][j] = real(k * lat.x[j][1]);
    }
    std::vector<const real*> fields;
    for (auto& f : storage) fields.push_back(f.data());
    const mdsl::SubParticleScaleDalrympleRogers2006 sps{real(1), real(1), 0};
    mdsl::Rates<2> s;
    for (const auto& p : lat.pairs) sps.pair(p, s, fields.data());
    CHECK(double(s.acc[0]) == Approx(rho0 * k * 0.9739214821433774).epsilon(mdsl_test::real_is_float ? 1e-4 : 1e-9));
    CHECK(std::abs(double(s.acc[1])) < 1e-9 * rho0 * k);
    // A wall neighbour: its fields are never gathered (stale or garbage), so only tau_i counts.
    mdsl::Pair<2> wall = lat.pairs[1];
    wall.fluid_j = false;
    storage[0][wall.j] = storage[1][wall.j] = storage[2][wall.j] = storage[3][wall.j] = real(NAN);
    mdsl::Rates<2> w;
    sps.pair(wall, w, fields.data());
    for (int a = 0; a < 2; ++a) {
        const double Ti[2] = {double(storage[2 * a][0]), double(storage[2 * a + 1][0])};
        const double expected = double(wall.m_j * wall.F) * (Ti[0] * double(wall.rij[0]) + Ti[1] * double(wall.rij[1]));
        CHECK(double(w.acc[std::size_t(a)]) == Approx(expected).epsilon(1e-12).margin(1e-30));
    }
}

TEST_CASE("Sun (2017) shifting: the closed-form smallest eigenvalue and the adjugate", "[models]") {
    // Q diag(e) Q^T for a rotation Q: eigenvalues e, whatever the rotation.
    const double c = std::cos(0.7), s = std::sin(0.7), c2 = std::cos(-1.2), s2 = std::sin(-1.2);
    const double Q[3][3] = {{c * c2, -s, c * s2}, {s * c2, c, s * s2}, {-s2, 0, c2}};
    for (const std::array<double, 3> e : {std::array<double, 3>{0.3, 0.7, 1.1}, std::array<double, 3>{0.5, 0.5, 0.9},
                                          std::array<double, 3>{0.9, 0.9, 0.2}, std::array<double, 3>{1.0, 1.0, 1.0}}) {
        std::array<real, 9> a{};
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                for (int k = 0; k < 3; ++k) a[i * 3 + j] += real(Q[i][k] * e[k] * Q[j][k]);
        const double smallest = *std::min_element(e.begin(), e.end());
        // sqrt(eps) where two eigenvalues coincide (the cubic's double root), round-off otherwise
        CHECK(double(mdsl::smallest_eigenvalue_symmetric<3>(a)) == Approx(smallest).margin(1e-7));
        // adj(A) g = det(A) A^-1 g: A adj(A) g = det(A) g
        const std::array<real, 3> g{0.3, -1.0, 2.0};
        const auto x = mdsl::adjugate_times<3>(a, g);
        const double det = e[0] * e[1] * e[2];
        for (int i = 0; i < 3; ++i) {
            double ax = 0;
            for (int j = 0; j < 3; ++j) ax += double(a[i * 3 + j]) * double(x[j]);
            CHECK(ax == Approx(det * double(g[i])).margin(1e-12));
        }
    }
    const std::array<real, 4> b{2, 1, 1, 2};  // eigenvalues 1 and 3
    CHECK(double(mdsl::smallest_eigenvalue_symmetric<2>(b)) == Approx(1.0));
    const auto y = mdsl::adjugate_times<2>(b, std::array<real, 2>{1, 0});  // det 3, A^-1 e_x = (2, -1)/3
    CHECK((double(y[0]) == Approx(2.0) && double(y[1]) == Approx(-1.0)));
}
