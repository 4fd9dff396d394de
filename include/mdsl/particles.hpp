#pragma once
// Particle storage for the generated solvers: structure of arrays, kept in cell order.
//
// Every step the neighbour grid sorts the particles by cell (counting sort) and `reorder` applies
// that permutation to the state arrays, so that the particles of a row of cells are one contiguous
// index range and the pair loops stream through memory. Rates (acceleration, density rate) and
// the per-particle terms (p/rho^2, sound speed) are recomputed after each sort and never permuted.
#include <array>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "config.hpp"
#include "geometry.hpp"
#include "neighbour_grid.hpp"

namespace mdsl {

enum class Kind : std::uint8_t { fluid = 0, boundary = 1 };

template <int Dim>
struct Particles {
    // State, permuted with the particles. The rates are evaluated at this state: inside a step
    // the integrator moves it to where its scheme evaluates them.
    std::array<std::vector<real>, Dim> pos;       // position
    std::array<std::vector<real>, Dim> vel;       // velocity
    std::vector<real> rho;                        // density
    std::vector<std::uint32_t> id;                // stable identity: fluid first, then walls
    std::vector<std::uint8_t> kind;               // Kind as a byte, for the snapshots
    // The state at the start of the step, for schemes that go back to it and for the wall
    // crossing test; permuted with the particles where it is in use (empty otherwise).
    std::array<std::vector<real>, Dim> pos_start;
    std::array<std::vector<real>, Dim> vel_start;
    std::vector<real> rho_start;
    // The state a scheme carries from one step to the next (Verlet's velocity and density of the
    // step before): `carried[k][i]`, allocated only by a scheme that needs it (`carry`) and
    // permuted by every reorder, so it can never stay behind in an old order. The integrators are
    // constexpr objects that hold no state of their own: what they keep per particle lives here.
    std::vector<std::vector<real>> carried;
    // A wall particle's offset to its mirror image through the wall surface, for wall models
    // that sample the fluid there (wall_mirror.hpp; empty otherwise); permuted by every reorder.
    std::array<std::vector<real>, Dim> wall_image;

    // Rates and per-particle terms, recomputed every step in the current order.
    std::array<std::vector<real>, Dim> acc;       // dv/dt
    std::vector<real> drho;                       // drho/dt
    std::vector<real> pressure;                   // p(rho), from the equation of state
    std::vector<real> p_rho2;                     // p / rho^2, used by every pair
    std::vector<real> inv_rho;                    // 1 / rho, so pairs multiply, not divide
    std::vector<real> sound;                      // local speed of sound
    std::vector<real> approach;                   // max_j h |v_ij . r_ij| / (r^2 + eta^2), for the CFL
    // Per-particle arrays of the models that gather something before a sweep (a renormalised
    // density gradient, a strain rate, ...): `fields[k][i]`, laid out by the generated code
    // (`field_*` constants); recomputed each evaluation, like the rates.
    std::vector<std::vector<real>> fields;
    // The per-particle values the SIMD pair sweep stages (lanes.hpp), column after column in the
    // lanes' precision: written before each lane sweep by the generated LaneSource.
    std::vector<float> lane_columns_float;
    std::vector<double> lane_columns_double;
    template <class S>
    std::vector<S>& lane_columns() {
        if constexpr (std::is_same_v<S, float>) {
            return lane_columns_float;
        } else {
            return lane_columns_double;
        }
    }

    std::size_t size() const { return rho.size(); }

    void add(const Vec<Dim>& p, Kind k, real density) {
        for (int d = 0; d < Dim; ++d) {
            pos[d].push_back(p[d]);
            vel[d].push_back(real(0));
        }
        rho.push_back(density);
        id.push_back(static_cast<std::uint32_t>(id.size()));
        kind.push_back(static_cast<std::uint8_t>(k));
    }

    // Size the rate arrays to the current particle count (after adding or removing particles).
    void resize_rates() {
        const std::size_t n = size();
        for (int d = 0; d < Dim; ++d) acc[d].assign(n, real(0));
        drho.assign(n, real(0));
        resize_terms();
    }

    // Size the per-particle terms and the fields (everything recomputed each evaluation).
    void resize_terms() {
        const std::size_t n = size();
        pressure.assign(n, real(0));
        p_rho2.assign(n, real(0));
        inv_rho.assign(n, real(0));
        sound.assign(n, real(0));
        approach.assign(n, real(0));
        for (auto& f : fields) f.assign(n, real(0));
        field_ptrs_.clear();
        for (auto& f : fields) field_ptrs_.push_back(f.data());
    }

    // Allocates `count` carried arrays (zero) for the current particles, once: a second call with
    // the same count keeps what they hold.
    void carry(std::size_t count) {
        if (carried.size() == count) return;
        carried.assign(count, std::vector<real>(size(), real(0)));
    }

    // Makes room for `count` field arrays (the generated code's n_fields).
    void resize_fields(std::size_t count) {
        fields.resize(count);
        resize_rates();
    }

    // fields[k].data() for every k, as the models' gather and pair functions take them.
    real* const* field_pointers() { return field_ptrs_.data(); }
    const real* const* field_pointers() const { return field_ptrs_.data(); }

    // New order: place k takes the particle that was at order[k]; only the first n_keep places are
    // kept (the grid sorts particles that left the domain to the end). With `keep_rates` the
    // rates (acceleration, density rate) travel with the particles too: for a move between two
    // steps that the next step's scheme reads them across (particle shifting).
    //
    // Each real array is gathered into `pressure` and swapped with it, so pressure ends up holding
    // a stale buffer: it is only ever written before it is read (the equation of state's pass,
    // and the snapshot's refresh), so it doubles as the permutation's scratch and the particles
    // carry no separate n-long scratch array of reals (8 bytes per particle).
    void reorder(const std::vector<std::uint32_t>& order, std::size_t n_keep, bool keep_rates = false) {
        // Whether the terms are sized for another count (or not yet at all): p_rho2 is resized
        // with pressure and never used as scratch.
        const bool resize = p_rho2.size() != n_keep;
        if (keep_rates) {
            for (int d = 0; d < Dim; ++d) permute(acc[d], order, n_keep);
            permute(drho, order, n_keep);
        }
        for (int d = 0; d < Dim; ++d) {
            permute(pos[d], order, n_keep);
            permute(vel[d], order, n_keep);
            if (!pos_start[d].empty()) permute(pos_start[d], order, n_keep);
            if (!vel_start[d].empty()) permute(vel_start[d], order, n_keep);
            if (!wall_image[d].empty()) permute(wall_image[d], order, n_keep);
        }
        permute(rho, order, n_keep);
        if (!rho_start.empty()) permute(rho_start, order, n_keep);
        for (auto& c : carried) permute(c, order, n_keep);
        permute(id, order, n_keep);
        permute(kind, order, n_keep);
        pressure.resize(n_keep);  // a stale permuted buffer; recomputed before it is read
        if (resize) {
            if (keep_rates) resize_terms();
            else resize_rates();
        }
    }

    // Copies the state into the start-of-step arrays (positions always; velocities and densities
    // when `all`, for schemes that go back to them).
    void save_start(bool all) {
        for (int d = 0; d < Dim; ++d) {
            pos_start[d] = pos[d];
            if (all) vel_start[d] = vel[d];
        }
        if (all) rho_start = rho;
    }

    // Every array, for a checkpoint (checkpoint.hpp): the state and what the scheme carries, and
    // also the rates and terms of the last evaluation, which a scheme may read at the start of
    // its next step (leapfrog's kick with the forces of the step before), so that a continued run
    // starts its next step from exactly the numbers the stopped run would have.
    template <class Archive>
    void checkpoint(Archive& a) {
        for (int d = 0; d < Dim; ++d) {
            const std::string k = "." + std::to_string(d);
            a.values(("particles.pos" + k).c_str(), pos[d]);
            a.values(("particles.vel" + k).c_str(), vel[d]);
            a.values(("particles.pos_start" + k).c_str(), pos_start[d]);
            a.values(("particles.vel_start" + k).c_str(), vel_start[d]);
            a.values(("particles.wall_image" + k).c_str(), wall_image[d]);
            a.values(("particles.acc" + k).c_str(), acc[d]);
        }
        a.values("particles.rho", rho);
        a.values("particles.id", id);
        a.values("particles.kind", kind);
        a.values("particles.rho_start", rho_start);
        a.values("particles.drho", drho);
        a.values("particles.pressure", pressure);
        a.values("particles.p_rho2", p_rho2);
        a.values("particles.inv_rho", inv_rho);
        a.values("particles.sound", sound);
        a.values("particles.approach", approach);
        std::uint64_t n_carried = carried.size(), n_fields = fields.size();
        a.value("particles.carried", n_carried);
        a.value("particles.fields", n_fields);
        carried.resize(std::size_t(n_carried));
        fields.resize(std::size_t(n_fields));
        for (std::size_t k = 0; k < carried.size(); ++k) a.values(("particles.carried." + std::to_string(k)).c_str(), carried[k]);
        for (std::size_t k = 0; k < fields.size(); ++k) a.values(("particles.field." + std::to_string(k)).c_str(), fields[k]);
        field_ptrs_.clear();
        for (auto& f : fields) field_ptrs_.push_back(f.data());
    }

private:
    std::vector<real*> field_ptrs_;
    std::vector<std::uint32_t> scratch_u32_;
    std::vector<std::uint8_t> scratch_u8_;

    std::vector<real>& scratch(real*) { return pressure; }
    std::vector<std::uint32_t>& scratch(std::uint32_t*) { return scratch_u32_; }
    std::vector<std::uint8_t>& scratch(std::uint8_t*) { return scratch_u8_; }

    template <class T>
    void permute(std::vector<T>& v, const std::vector<std::uint32_t>& order, std::size_t n_keep) {
        apply_permutation(v, order, scratch(static_cast<T*>(nullptr)), n_keep);
    }
};

}  // namespace mdsl
