// The arithmetic a model's pair term may use so that one formula serves both pair loops: the
// scalar loop (T = real, one pair at a time) and the SIMD lanes (T a lane vector, several pairs
// at once; include/mdsl/lanes.hpp). A term written with these is the same expression in both:
//   lit<T>(c)          a constant of the scene as a T (a lane vector broadcasts it),
//   select(m, a, b)    a where m holds, else b (m a bool, or one bit per lane),
//   sqrt, abs, max     per lane,
//   sum, hmax          a lane vector's sum and largest element (the identity on a scalar).
// This header knows only the scalars; lanes.hpp adds the lane vectors (a specialisation of `ops`,
// found where a model's term is instantiated, so the models need not include it).
#pragma once

#include <cmath>
#include <type_traits>
#include <utility>

#include "mdsl/config.hpp"

namespace mdsl {
namespace lanes {

namespace detail {
template <class T, class = void>
struct scalar_of {
    using type = T;
};
template <class T>
struct scalar_of<T, std::void_t<typename T::value_type>> {
    using type = typename T::value_type;
};
}  // namespace detail

// The element type of T (T itself for a scalar) and what a comparison of two T gives.
template <class T>
using scalar_t = typename detail::scalar_of<T>::type;
template <class T>
using mask_t = decltype(std::declval<T>() < std::declval<T>());

// The operations on T; this is the scalar one.
template <class T, class = void>
struct ops {
    MDSL_INLINE static constexpr T select(bool m, const T& a, const T& b) { return m ? a : b; }
    MDSL_INLINE static T sqrt(const T& x) { return std::sqrt(x); }
    MDSL_INLINE static T abs(const T& x) { return std::abs(x); }
    MDSL_INLINE static constexpr T max(const T& a, const T& b) { return a > b ? a : b; }
    MDSL_INLINE static T sum(const T& x) { return x; }
    MDSL_INLINE static T hmax(const T& x) { return x; }
};

// For the overloads of a lane vector beside a function of `real`: a call with an int or another
// scalar (kernel.W(0)) must convert to real, not become a template of that scalar.
template <class T>
using lanes_only = std::enable_if_t<!std::is_arithmetic_v<T>>;

template <class T>
MDSL_INLINE constexpr T lit(real x) {
    return T(scalar_t<T>(x));
}
template <class T>
MDSL_INLINE constexpr T select(const mask_t<T>& m, const T& a, const T& b) {
    return ops<T>::select(m, a, b);
}
template <class T>
MDSL_INLINE T sqrt(const T& x) {
    return ops<T>::sqrt(x);
}
template <class T>
MDSL_INLINE T abs(const T& x) {
    return ops<T>::abs(x);
}
template <class T>
MDSL_INLINE constexpr T max(const T& a, const T& b) {
    return ops<T>::max(a, b);
}
template <class T>
MDSL_INLINE scalar_t<T> sum(const T& x) {
    return ops<T>::sum(x);
}
template <class T>
MDSL_INLINE scalar_t<T> hmax(const T& x) {
    return ops<T>::hmax(x);
}

// A kernel's W, F and L of a real and of a lane vector of distances, from its generic W_of, F_of
// and L_of: `struct WendlandC2 : lanes::KernelOfLanes<WendlandC2<Dim>>`.
template <class Kernel>
struct KernelOfLanes {
    constexpr real W(real r) const { return self().W_of(r); }
    constexpr real F(real r) const { return self().F_of(r); }
    constexpr real L(real r) const { return self().L_of(r); }
    template <class V, class = lanes_only<V>>
    MDSL_INLINE V W(const V& r) const {
        return self().W_of(r);
    }
    template <class V, class = lanes_only<V>>
    MDSL_INLINE V F(const V& r) const {
        return self().F_of(r);
    }
    template <class V, class = lanes_only<V>>
    MDSL_INLINE V L(const V& r) const {
        return self().L_of(r);
    }

private:
    MDSL_INLINE constexpr const Kernel& self() const { return static_cast<const Kernel&>(*this); }
};

}  // namespace lanes
}  // namespace mdsl
