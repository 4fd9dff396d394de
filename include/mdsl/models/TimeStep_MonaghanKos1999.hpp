#pragma once
// The variable time step of Monaghan & Kos (1999), "Solitary waves on a Cretan beach",
// J. Waterway, Port, Coastal, Ocean Eng. 125:145-154 (as DualSPHysics uses it):
//
//   dt = CFL * min( sqrt(h / max_i |a_i|),  h / (max_i c_i + max_ij |mu_ij|) ),
//
// the force limit and the acoustic limit (mu_ij: PairApproach_Monaghan1992.hpp), and, with
// laminar viscosity, the viscous limit 0.125 h^2 / nu of Morris, Fox & Zhu (1997) (not scaled by
// the CFL number; `dt_viscous` is infinite without viscosity). The acoustic limit uses at least
// c0, so a fluid at rest still gets the step its sound speed needs.
#include <algorithm>
#include <cmath>
#include <limits>

#include "../config.hpp"
#include "../time_step.hpp"

namespace mdsl {

struct TimeStepMonaghanKos1999 {
    real cfl;         // Courant number
    real h;           // smoothing length
    real c0;          // sound speed at rest
    real dt_viscous;  // 0.125 h^2 / nu, or infinity

    StepSummary next(const StepMaxima& m) const {
        StepSummary s;
        const real dt_force = m.acc > 0 ? std::sqrt(h / m.acc) : std::numeric_limits<real>::infinity();
        const real dt_acoustic = h / (std::max(m.sound, c0) + m.approach);
        s.limits.force = cfl * dt_force;
        s.limits.acoustic = cfl * dt_acoustic;
        s.limits.viscous = dt_viscous;
        // In this order, so that a NaN limit (a broken state) reaches dt_next and the guard.
        s.dt_next = std::min(cfl * std::min(dt_force, dt_acoustic), dt_viscous);
        s.max_speed = m.speed;
        s.unhealthy = m.unhealthy;
        return s;
    }
};

}  // namespace mdsl
