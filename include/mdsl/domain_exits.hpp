// Where the particles that left the domain went out, so that a summary can say why water was lost.
//
// The neighbour grid sorts particles outside the domain [lo, hi) to its end and the solver drops
// them. Before they are dropped, record() files each one under the face of the domain box it is
// farthest beyond (x < lo_x, x >= hi_x, ...), notes whether it had passed through a wall first
// (WallPenetrations), and keeps apart those whose position is not finite at all: those did not
// leave, the run broke, and the solver stops with the guard's message instead of calling them
// "left the domain". Wall particles never move, so only fluid particles can leave once the run
// has started.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "mdsl/config.hpp"
#include "mdsl/particles.hpp"
#include "mdsl/wall_penetration.hpp"

namespace mdsl {

class DomainExits {
public:
    struct Face {
        std::size_t fluid = 0;       // fluid particles that left through this face
        std::size_t after_wall = 0;  // ... of them after passing through a wall
        double first_time = std::numeric_limits<double>::quiet_NaN();  // when the first one left
    };
    struct NonFinite {
        bool found = false;
        std::uint32_t id = 0;  // the lowest id among them
        real density = 0, speed = 0;
        std::array<real, 3> position{};
        std::size_t count = 0;
    };

    // Axis dim - 1 is the vertical (gravity acts along it): its faces are called bottom and top.
    DomainExits(int dim, const std::array<real, 3>& lo, const std::array<real, 3>& hi, const WallPenetrations* walls)
        : dim_(dim), lo_(lo), hi_(hi), walls_(walls), faces_(std::size_t(2 * dim)) {}

    // Files the particles order[n_inside..] (input indices of those the grid found outside), at
    // time t, before the caller drops them.
    template <int Dim>
    void record(const Particles<Dim>& ps, const std::vector<std::uint32_t>& order, std::size_t n_inside, double t) {
        for (std::size_t k = n_inside; k < order.size(); ++k) {
            const std::uint32_t i = order[k];
            const bool is_fluid = ps.kind[i] == static_cast<std::uint8_t>(Kind::fluid);
            bool finite = true;
            for (int d = 0; d < Dim; ++d) finite = finite && std::isfinite(ps.pos[d][i]);
            if (!finite) {
                ++non_finite_.count;
                if (!non_finite_.found || ps.id[i] < non_finite_.id) {
                    real speed2 = 0;
                    for (int d = 0; d < Dim; ++d) speed2 += ps.vel[d][i] * ps.vel[d][i];
                    non_finite_.found = true;
                    non_finite_.id = ps.id[i];
                    non_finite_.density = ps.rho[i];
                    non_finite_.speed = std::sqrt(speed2);
                    non_finite_.position = {};
                    for (int d = 0; d < Dim; ++d) non_finite_.position[d] = ps.pos[d][i];
                }
                continue;
            }
            if (!is_fluid) {
                ++walls_removed_;
                continue;
            }
            // The face the particle is farthest beyond (the grid's rule: inside is lo <= x < hi).
            int face = 0;
            real excess = -std::numeric_limits<real>::infinity();
            for (int d = 0; d < Dim; ++d) {
                const real x = ps.pos[d][i];
                if (x < lo_[d] && lo_[d] - x > excess) excess = lo_[d] - x, face = 2 * d;
                if (x >= hi_[d] && x - hi_[d] > excess) excess = x - hi_[d], face = 2 * d + 1;
            }
            Face& f = faces_[std::size_t(face)];
            if (f.fluid == 0) f.first_time = t;
            ++f.fluid;
            if (walls_ && walls_->flagged(ps.id[i])) ++f.after_wall;
            ++fluid_;
        }
    }

    int dim() const { return dim_; }
    const std::vector<Face>& faces() const { return faces_; }
    std::size_t fluid() const { return fluid_; }
    std::size_t walls_removed() const { return walls_removed_; }
    const NonFinite& non_finite() const { return non_finite_; }

    // Face k as an inequality and in words, e.g. "y < -0.086 m (the domain's bottom)".
    std::string face_text(int face) const {
        const int axis = face / 2;
        const bool upper = face % 2 == 1;
        const char* names[] = {"x", "y", "z"};
        char buf[96];
        std::snprintf(buf, sizeof buf, "%s %s %g m", names[axis], upper ? ">=" : "<",
                      static_cast<double>(upper ? hi_[std::size_t(axis)] : lo_[std::size_t(axis)]));
        std::string words;
        if (axis == dim_ - 1)
            words = upper ? "the domain's top" : "the domain's bottom";
        else
            words = std::string("the domain's ") + (upper ? "+" : "-") + names[axis] + " side";
        return std::string(buf) + " (" + words + ")";
    }
    // Face k as a JSON key: "x_min", "x_max", ...
    static std::string face_key(int face) {
        const char* names[] = {"x", "y", "z"};
        return std::string(names[face / 2]) + (face % 2 == 1 ? "_max" : "_min");
    }
    double bound(int face) const {
        return static_cast<double>(face % 2 == 1 ? hi_[std::size_t(face / 2)] : lo_[std::size_t(face / 2)]);
    }

    // The tallies, for a checkpoint (checkpoint.hpp). A run is only checkpointed while it is
    // healthy, so no non-finite particle is ever among them.
    template <class Archive>
    void checkpoint(Archive& a) {
        std::vector<std::uint64_t> fluid(faces_.size()), after(faces_.size());
        std::vector<double> first(faces_.size());
        for (std::size_t f = 0; f < faces_.size(); ++f)
            fluid[f] = faces_[f].fluid, after[f] = faces_[f].after_wall, first[f] = faces_[f].first_time;
        a.values("exits.fluid", fluid);
        a.values("exits.after_wall", after);
        a.values("exits.first_time", first);
        if (fluid.size() != faces_.size() || after.size() != faces_.size() || first.size() != faces_.size())
            throw std::runtime_error("the checkpoint's domain exits are not of a " + std::to_string(dim_) + "D domain");
        for (std::size_t f = 0; f < faces_.size(); ++f)
            faces_[f] = Face{std::size_t(fluid[f]), std::size_t(after[f]), first[f]};
        a.value("exits.fluid_total", fluid_);
        a.value("exits.walls_removed", walls_removed_);
    }

private:
    int dim_;
    std::array<real, 3> lo_, hi_;
    const WallPenetrations* walls_;
    std::vector<Face> faces_;
    std::size_t fluid_ = 0, walls_removed_ = 0;
    NonFinite non_finite_;
};

}  // namespace mdsl
