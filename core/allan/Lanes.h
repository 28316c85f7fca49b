#pragma once

// Vector lanes for the engine's kernels (GCC/Clang vector extensions). A kernel is written once
// as a template over its vector type and built twice: with 8-wide vectors for AVX-512, with
// 4-wide ones for AVX2 and the baseline (target_clones). Every build keeps the same number of
// running sums, each lane taking the same terms in the same order, and nothing is contracted
// into FMAs (the allan library builds with -ffp-contract=off), so all builds give the same bits.
// 8-wide vectors in an AVX2 or baseline function are lowered badly by GCC 12 (several times
// slower), hence the two instantiations instead of one 8-wide body for every target.

#include <atomic>
#include <cstddef>

namespace imutester::allan::lanes {

using Vec4 = double __attribute__((vector_size(32)));
using Vec8 = double __attribute__((vector_size(64)));

template <class V> inline constexpr std::size_t kWidth = sizeof(V) / sizeof(double);

// Unaligned load; by reference, since returning a vector type from a function compiled for the
// baseline ISA would change the ABI.
template <class V> [[gnu::always_inline]] inline void load(V& v, const double* p) noexcept {
    __builtin_memcpy(&v, p, sizeof v);
}

template <class V> [[gnu::always_inline]] inline void broadcast(V& v, double c) noexcept {
    for (std::size_t k = 0; k < kWidth<V>; ++k) {
        v[k] = c;
    }
}

// Tests turn the 8-wide builds off to compare them with the 4-wide ones on the same machine.
inline std::atomic<bool>& avx512Disabled() noexcept {
    static std::atomic<bool> disabled{false};
    return disabled;
}

// Whether the 8-wide builds run here (the processor is checked once).
inline bool hasAvx512() noexcept {
#if defined(__x86_64__) || defined(__i386__)
    static const bool supported = __builtin_cpu_supports("avx512f");
    return supported && !avx512Disabled().load(std::memory_order_relaxed);
#else
    return false;
#endif
}

} // namespace imutester::allan::lanes
