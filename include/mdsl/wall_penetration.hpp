// Fluid particles that passed through a wall: the tests, one per wall, and their tally.
//
// Dynamic boundary particles (Crespo et al. 2007) repel the fluid only through its pressure; a
// violent impact or too soft a fluid (too small a \soundspeed) can push fluid particles through
// all of a wall's layers, after which they fall out of the domain and are dropped. The run then
// ends "ok" with water lost through a wall. So each wall of the scene is lowered by mdslc to one
// of the tests below (compiler/lower.py, `ir.WallCheck*`), and the solver applies them to every
// fluid particle after every drift, counting each particle once.
//
// Walls lie half a spacing outside the surface written in the scene, their `layers` rows one
// spacing apart, so a wall covers a slab `layers * dx` thick beyond its surface:
//   - a flat wall (a line in 2D, a flat box) is passed when a particle's step crosses the far
//     face of that slab, going away from the fluid, at a point within the wall's extent as
//     written. A particle that reaches the far side around an open end of the wall (water going
//     over a ramp or off the end of a floor) crosses no face there and is not counted;
//   - a solid box or ball is hollow beneath its shell of `layers` rows: a fluid particle inside
//     the hollow can only have come through the shell.
// Each test is a few multiplications per fluid particle and wall: cheap next to the pair loop.
//
// Periodic axes: the sort wraps pos into the period, not pos_start, so a step may read from an
// unwrapped start to a wrapped end, a whole period apart along a periodic axis. That is safe:
// no wall stands across a periodic axis (mdslc refuses one), so no crossing is along it; the flat
// walls lying along it span the period, and mdslc makes their surface three periods long from
// lo - L along it, so the crossing point of any such step, within one period of the wall, is
// inside the surface; solids test only the end point.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "mdsl/config.hpp"

namespace mdsl {

template <int Dim>
using Point = std::array<real, Dim>;

template <int Dim>
constexpr real dot_offset(const Point<Dim>& p, const Point<Dim>& origin, const Point<Dim>& direction) {
    real s = 0;
    for (int d = 0; d < Dim; ++d) s += (p[d] - origin[d]) * direction[d];
    return s;
}

// A flat wall: its surface passes through `origin` with unit normal `away` (pointing out of the
// fluid) and spans `origin + sum_k u_k along[k]` for 0 <= u_k <= length[k]; its layers fill
// 0 < s < thickness beyond it (s the distance along `away`).
template <int Dim>
struct FlatWallCrossing {
    Point<Dim> origin;
    Point<Dim> away;
    std::array<Point<Dim>, Dim - 1> along;
    std::array<real, Dim - 1> length;
    real thickness;

    // True when the step from `before` to `now` leaves the far face of the wall within its extent.
    constexpr bool passed(const Point<Dim>& before, const Point<Dim>& now) const {
        const real s0 = dot_offset<Dim>(before, origin, away);
        const real s1 = dot_offset<Dim>(now, origin, away);
        if (!(s0 <= thickness && s1 > thickness)) return false;
        const real f = (thickness - s0) / (s1 - s0);
        Point<Dim> q{};
        for (int d = 0; d < Dim; ++d) q[d] = before[d] + f * (now[d] - before[d]);
        for (int k = 0; k < Dim - 1; ++k) {
            const real u = dot_offset<Dim>(q, origin, along[k]);
            if (!(u >= 0 && u <= length[k])) return false;
        }
        return true;
    }
};

// A solid box [lo, hi] (its faces are the wall surface) whose shell is thickness[d] deep along
// axis d; the hollow inside it holds no wall particles.
template <int Dim>
struct SolidBoxInterior {
    Point<Dim> lo;
    Point<Dim> hi;
    Point<Dim> thickness;

    constexpr bool passed(const Point<Dim>&, const Point<Dim>& now) const {
        for (int d = 0; d < Dim; ++d)
            if (!(now[d] > lo[d] + thickness[d] && now[d] < hi[d] - thickness[d])) return false;
        return true;
    }
};

// A solid ball (circle in 2D) whose shell reaches down to `inner_radius` from the centre.
template <int Dim>
struct SolidBallInterior {
    Point<Dim> centre;
    real inner_radius;

    constexpr bool passed(const Point<Dim>&, const Point<Dim>& now) const {
        real r2 = 0;
        for (int d = 0; d < Dim; ++d) r2 += (now[d] - centre[d]) * (now[d] - centre[d]);
        return r2 < inner_radius * inner_radius;
    }
};

// Which fluid particles passed through which wall, by particle id, each counted once.
//
// flag() is called from the parallel check loop of the generated solver, each particle's id by
// the thread that owns the particle, so no two threads write one entry; tally() then counts the
// new entries serially, in id order, so the counts and the first penetration do not depend on
// the thread count.
class WallPenetrations {
public:
    static constexpr std::int32_t none = -1;

    struct First {
        bool found = false;
        std::uint32_t id = 0;
        std::int32_t wall = none;
        std::uint64_t step = 0;
        double time = 0;
    };

    WallPenetrations(std::vector<std::string> wall_names, std::size_t n_ids)
        : names_(std::move(wall_names)), per_wall_(names_.size(), 0), wall_of_(n_ids, none), counted_(n_ids, 0) {}

    bool flagged(std::uint32_t id) const { return wall_of_[id] != none; }
    void flag(std::uint32_t id, std::int32_t wall) { wall_of_[id] = wall; }

    // Counts the particles flagged since the last call (`newly` of them, as the check loop
    // returned), at the end of step `step`, time `t`.
    void tally(std::size_t newly, std::uint64_t step, double t) {
        if (newly == 0) return;
        for (std::size_t id = 0; id < wall_of_.size(); ++id) {
            if (wall_of_[id] == none || counted_[id]) continue;
            counted_[id] = 1;
            ++per_wall_[std::size_t(wall_of_[id])];
            ++total_;
            if (!first_.found) first_ = First{true, std::uint32_t(id), wall_of_[id], step, t};
        }
    }

    std::size_t total() const { return total_; }
    const std::vector<std::size_t>& per_wall() const { return per_wall_; }
    const std::vector<std::string>& names() const { return names_; }
    const First& first() const { return first_; }

    // The tallies by particle id, for a checkpoint (checkpoint.hpp).
    template <class Archive>
    void checkpoint(Archive& a) {
        const std::size_t n_walls = per_wall_.size(), n_ids = wall_of_.size();
        std::vector<std::uint64_t> per_wall(per_wall_.begin(), per_wall_.end());
        a.values("walls.per_wall", per_wall);
        a.values("walls.wall_of", wall_of_);
        a.values("walls.counted", counted_);
        if (per_wall.size() != n_walls || wall_of_.size() != n_ids || counted_.size() != n_ids)
            throw std::runtime_error("the checkpoint's wall tallies are not of this scene's walls and particles");
        per_wall_.assign(per_wall.begin(), per_wall.end());
        a.value("walls.total", total_);
        a.value("walls.first.found", first_.found);
        a.value("walls.first.id", first_.id);
        a.value("walls.first.wall", first_.wall);
        a.value("walls.first.step", first_.step);
        a.value("walls.first.time", first_.time);
    }

private:
    std::vector<std::string> names_;
    std::vector<std::size_t> per_wall_;
    std::vector<std::int32_t> wall_of_;   // by particle id: the wall it passed, or none
    std::vector<std::uint8_t> counted_;   // by particle id: already in the tally
    std::size_t total_ = 0;
    First first_;
};

}  // namespace mdsl
