#include "allan/Deviation.h"

#include "allan/Confidence.h"
#include "allan/Lanes.h"
#include "allan/NoiseIdentification.h"
#include "io/InputError.h"
#include "io/ParallelFor.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

namespace imutester::allan {
namespace {

using Index = std::size_t;

// Terms are summed in fixed blocks and the block sums added in order, so a result does not
// depend on the number of threads or on which core ran which block.
constexpr Index kBlock = 4096;
// Jobs whose taps at one block read at most this many samples between them share one sweep over
// the data (what they read stays in L2; see planTiles); the others get a sweep each.
constexpr Index kTiledSpan = 24576;
// Below this many terms in all, threads cost more than they bring.
constexpr Index kParallelWork = 1 << 20;

// The overlapping kernels keep sixteen running sums in 4-wide vectors (GCC vector extensions:
// four AVX2 registers, or eight SSE2 ones in the baseline clone), or for the hottest ones also in
// 8-wide AVX-512 vectors (lanes::, Lanes.h); lane k takes the terms i = k mod 16. That hides the
// adds' latency without reassociating anything: every build adds the same numbers in the same
// order, so AVX-512, AVX2 and baseline builds give bit-identical results.
using lanes::Vec4;
using lanes::Vec8;
constexpr Index kLanes = 16;

inline void load4(Vec4& v, const double* p) noexcept {
    lanes::load(v, p);
}

inline double combineLanes(const double (&lane)[kLanes]) noexcept {
    double half[kLanes / 2];
    for (Index k = 0; k < kLanes / 2; ++k) {
        half[k] = lane[k] + lane[k + kLanes / 2];
    }
    return ((half[0] + half[4]) + (half[2] + half[6])) +
           ((half[1] + half[5]) + (half[3] + half[7]));
}

template <class V>
[[gnu::always_inline]] inline double combineLanes(const V (&s)[kLanes / lanes::kWidth<V>],
                                                  const double (&tail)[kLanes]) noexcept {
    constexpr Index w = lanes::kWidth<V>;
    double lane[kLanes];
    for (Index k = 0; k < kLanes; ++k) {
        lane[k] = s[k / w][k % w] + tail[k];
    }
    return combineLanes(lane);
}

// Sum over i in [begin, end) of (x[i+2m] - 2 x[i+m] + x[i])^2: OADEV's terms (SP 1065 eq. 11).
template <class V>
[[gnu::always_inline]] inline double secondDifferences(const double* x, Index m, Index begin,
                                                       Index end) noexcept {
    constexpr Index w = lanes::kWidth<V>;
    const double* a = x;
    const double* b = x + m;
    const double* c = x + 2 * m;
    V s[kLanes / w] = {};
    Index i = begin;
    for (; i + kLanes <= end; i += kLanes) {
        for (Index j = 0; j < kLanes / w; ++j) {
            const Index k = i + w * j;
            V va, vb, vc;
            lanes::load(va, a + k);
            lanes::load(vb, b + k);
            lanes::load(vc, c + k);
            const V d = (vc - 2.0 * vb) + va;
            s[j] += d * d;
        }
    }
    double tail[kLanes] = {};
    for (Index k = 0; i < end; ++i, ++k) {
        const double d = (c[i] - 2.0 * b[i]) + a[i];
        tail[k] = d * d;
    }
    return combineLanes<V>(s, tail);
}

[[gnu::target("avx512f")]] double sumSecondDifferences512(const double* x, Index m, Index begin,
                                                          Index end) {
    return secondDifferences<Vec8>(x, m, begin, end);
}

[[gnu::target_clones("avx2", "default")]] double sumSecondDifferences256(const double* x, Index m,
                                                                         Index begin, Index end) {
    return secondDifferences<Vec4>(x, m, begin, end);
}

double sumSecondDifferences(const double* x, Index m, Index begin, Index end) {
    return lanes::hasAvx512() ? sumSecondDifferences512(x, m, begin, end)
                              : sumSecondDifferences256(x, m, begin, end);
}

// secondDifferences at m, m+1, m+2 and m+3 over the same terms, x[i] loaded once for the four.
template <class V>
[[gnu::always_inline]] inline void secondDifferencesFour(const double* x, Index m, Index begin,
                                                         Index end, double (&out)[4]) noexcept {
    constexpr Index w = lanes::kWidth<V>;
    V s[4][kLanes / w] = {};
    Index i = begin;
    for (; i + kLanes <= end; i += kLanes) {
        for (Index j = 0; j < kLanes / w; ++j) {
            const Index k = i + w * j;
            V va;
            lanes::load(va, x + k);
            for (Index f = 0; f < 4; ++f) {
                V vb, vc;
                lanes::load(vb, x + (m + f) + k);
                lanes::load(vc, x + 2 * (m + f) + k);
                const V d = (vc - 2.0 * vb) + va;
                s[f][j] += d * d;
            }
        }
    }
    for (Index f = 0; f < 4; ++f) {
        const double* b = x + (m + f);
        const double* c = x + 2 * (m + f);
        double tail[kLanes] = {};
        for (Index t = i, k = 0; t < end; ++t, ++k) {
            const double d = (c[t] - 2.0 * b[t]) + x[t];
            tail[k] = d * d;
        }
        out[f] = combineLanes<V>(s[f], tail);
    }
}

[[gnu::target("avx512f")]] void sumSecondDifferencesFour512(const double* x, Index m, Index begin,
                                                            Index end, double (&out)[4]) {
    secondDifferencesFour<Vec8>(x, m, begin, end, out);
}

[[gnu::target_clones("avx2", "default")]] void
sumSecondDifferencesFour256(const double* x, Index m, Index begin, Index end, double (&out)[4]) {
    secondDifferencesFour<Vec4>(x, m, begin, end, out);
}

void sumSecondDifferencesFour(const double* x, Index m, Index begin, Index end, double (&out)[4]) {
    if (lanes::hasAvx512()) {
        sumSecondDifferencesFour512(x, m, begin, end, out);
    } else {
        sumSecondDifferencesFour256(x, m, begin, end, out);
    }
}

// Sum over i in [begin, end) of (x[i+3m] - 3 x[i+2m] + 3 x[i+m] - x[i])^2: OHDEV's terms
// (SP 1065 eq. 18).
[[gnu::target_clones("avx2", "default")]] double sumThirdDifferences(const double* x, Index m,
                                                                     Index begin, Index end) {
    const double* a = x;
    const double* b = x + m;
    const double* c = x + 2 * m;
    const double* d = x + 3 * m;
    Vec4 s[4] = {};
    Index i = begin;
    for (; i + kLanes <= end; i += kLanes) {
        for (Index j = 0; j < 4; ++j) {
            const Index k = i + 4 * j;
            Vec4 va, vb, vc, vd;
            load4(va, a + k);
            load4(vb, b + k);
            load4(vc, c + k);
            load4(vd, d + k);
            const Vec4 e = (vd - va) - 3.0 * (vc - vb);
            s[j] += e * e;
        }
    }
    double tail[kLanes] = {};
    for (Index k = 0; i < end; ++i, ++k) {
        const double e = (d[i] - a[i]) - 3.0 * (c[i] - b[i]);
        tail[k] = e * e;
    }
    return combineLanes(s, tail);
}

// Non-overlapping second differences, terms j in [begin, end) at stride m (SP 1065 eq. 7).
double sumStridedSecondDifferences(const double* x, Index m, Index begin, Index end) {
    double s = 0.0;
    for (Index j = begin; j < end; ++j) {
        const double d = (x[(j + 2) * m] - 2.0 * x[(j + 1) * m]) + x[j * m];
        s += d * d;
    }
    return s;
}

// Non-overlapping third differences (SP 1065 eq. 17).
double sumStridedThirdDifferences(const double* x, Index m, Index begin, Index end) {
    double s = 0.0;
    for (Index j = begin; j < end; ++j) {
        const double e = (x[(j + 3) * m] - x[j * m]) - 3.0 * (x[(j + 2) * m] - x[(j + 1) * m]);
        s += e * e;
    }
    return s;
}

// Inclusive prefix sums of the four lanes: (a, a+b, a+b+c, a+b+c+d).
[[gnu::always_inline]] inline void prefix4(Vec4& v) noexcept {
    const Vec4 zero = {};
    v += __builtin_shufflevector(v, zero, 4, 0, 1, 2);
    v += __builtin_shufflevector(v, zero, 4, 4, 0, 1);
}

// prefix4 on each 4-lane quarter of a vector.
[[gnu::always_inline]] inline void prefixQuarters(Vec4& v) noexcept {
    prefix4(v);
}
[[gnu::always_inline]] inline void prefixQuarters(Vec8& v) noexcept {
    const Vec8 zero = {};
    v += __builtin_shufflevector(v, zero, 8, 0, 1, 2, 8, 4, 5, 6);
    v += __builtin_shufflevector(v, zero, 8, 8, 0, 1, 8, 8, 4, 5);
}

// Adds c to the quarter of v whose first lane is `first`, leaving the other lanes as they are
// (not even adding 0).
[[gnu::always_inline]] inline void addToQuarter(Vec4& v, Index, double c) noexcept {
    v += Vec4{c, c, c, c};
}
[[gnu::always_inline]] inline void addToQuarter(Vec8& v, Index first, double c) noexcept {
    const Vec8 sum = v + Vec8{c, c, c, c, c, c, c, c};
    v = first == 0 ? __builtin_shufflevector(sum, v, 0, 1, 2, 3, 12, 13, 14, 15)
                   : __builtin_shufflevector(v, sum, 0, 1, 2, 3, 12, 13, 14, 15);
}

// Sum over i in [begin, end) of x[i+2m] - 2 x[i+m] + x[i], not squared: MDEV's first term.
[[gnu::always_inline]] inline double sumOfSecondDifferences(const double* x, Index m, Index begin,
                                                            Index end) noexcept {
    const double* a = x;
    const double* b = x + m;
    const double* c = x + 2 * m;
    Vec4 s[4] = {};
    Index i = begin;
    for (; i + kLanes <= end; i += kLanes) {
        for (Index j = 0; j < 4; ++j) {
            const Index k = i + 4 * j;
            Vec4 va, vb, vc;
            load4(va, a + k);
            load4(vb, b + k);
            load4(vc, c + k);
            s[j] += (vc - 2.0 * vb) + va;
        }
    }
    double tail[kLanes] = {};
    for (Index k = 0; i < end; ++i, ++k) {
        tail[k] = (c[i] - 2.0 * b[i]) + a[i];
    }
    return combineLanes(s, tail);
}

// MDEV's terms (SP 1065 eq. 14): z_j = sum_{i=j}^{j+m-1} (x[i+2m] - 2x[i+m] + x[i]), summed as
// z_j^2 over j in [begin, end). With S the prefix sum of the phase (S[k] = x[0] + ... + x[k-1]),
// z_j = S[j+3m] - 3 S[j+2m] + 3 S[j+m] - S[j]: OHDEV's third difference one integration up. The
// block's first term z_begin is its local origin, summed directly; the others are z_begin plus a
// prefix sum of w_i = z_{i+1} - z_i = x[i+3m] - 3x[i+2m] + 3x[i+m] - x[i]. A block that
// continues its restart segment starts instead from z, the previous block's z_end, and when
// `carry` is set the block leaves its own z_end in z. Taking these
// differences of the phase itself, not of S, keeps every partial sum near the size of the terms:
// S of a long series is 1e10 times larger, and its roundings would swamp z at small m. The prefix
// sums run sixteen at a time in vector registers (in-lane shifts, then one carry add per sixteen
// terms), so no term waits on the one before it. Every clone adds the same numbers in the same
// order, as the other kernels do.
template <class V>
[[gnu::always_inline]] inline double modifiedTerms(const double* x, Index m, Index begin, Index end,
                                                   bool restart, bool carry,
                                                   double& zNext) noexcept {
    constexpr Index w = lanes::kWidth<V>;
    constexpr Index groups = kLanes / w;
    const double z0 = restart ? sumOfSecondDifferences(x, m, begin, begin + m) : zNext;
    const double* a = x;
    const double* b = x + m;
    const double* c = x + 2 * m;
    const double* d = x + 3 * m;
    V s[groups] = {};
    V running; // z_i at the group's first w_i
    lanes::broadcast(running, z0);
    // Group i..i+15 of w gives the terms z_{i+1}..z_{i+16}; w_i is read for i <= end - 2. Its
    // four quarters are prefix-summed each, then carried one into the next.
    Index i = begin;
    for (; i + kLanes + 1 <= end; i += kLanes) {
        V p[groups];
        for (Index j = 0; j < groups; ++j) {
            const Index k = i + w * j;
            V va, vb, vc, vd;
            lanes::load(va, a + k);
            lanes::load(vb, b + k);
            lanes::load(vc, c + k);
            lanes::load(vd, d + k);
            p[j] = (vd - va) - 3.0 * (vc - vb);
            prefixQuarters(p[j]);
        }
        for (Index q = 1; q < 4; ++q) {
            const Index last = 4 * q - 1; // the previous quarter's last lane
            addToQuarter(p[4 * q / w], 4 * q % w, p[last / w][last % w]);
        }
        for (Index j = 0; j < groups; ++j) {
            const V z = running + p[j];
            s[j] += z * z;
        }
        V carried;
        lanes::broadcast(carried, p[groups - 1][w - 1]);
        running += carried;
    }
    double tail[kLanes] = {};
    double z = running[0];
    for (Index k = 0; i + 1 < end; ++i, ++k) {
        z += (d[i] - a[i]) - 3.0 * (c[i] - b[i]);
        tail[k] = z * z;
    }
    if (carry) { // z_end; w_{end-1} exists when end < the number of terms
        zNext = z + ((d[end - 1] - a[end - 1]) - 3.0 * (c[end - 1] - b[end - 1]));
    }
    return combineLanes<V>(s, tail) + z0 * z0;
}

[[gnu::target("avx512f")]] double sumModifiedTerms512(const double* x, Index m, Index begin,
                                                      Index end, bool restart, bool carry,
                                                      double& zNext) {
    return modifiedTerms<Vec8>(x, m, begin, end, restart, carry, zNext);
}

[[gnu::target_clones("avx2", "default")]] double sumModifiedTerms256(const double* x, Index m,
                                                                     Index begin, Index end,
                                                                     bool restart, bool carry,
                                                                     double& zNext) {
    return modifiedTerms<Vec4>(x, m, begin, end, restart, carry, zNext);
}

double sumModifiedTerms(const double* x, Index m, Index begin, Index end, bool restart, bool carry,
                        double& zNext) {
    return lanes::hasAvx512() ? sumModifiedTerms512(x, m, begin, end, restart, carry, zNext)
                              : sumModifiedTerms256(x, m, begin, end, restart, carry, zNext);
}

// TOTDEV extends the series by odd reflection at both ends, x*(-j) = 2x(0) - x(j) and
// x*(N-1+j) = 2x(N-1) - x(N-1-j) (SP 1065 eq. 25): a fixed index map, read here as reversed
// loads instead of a reflected copy of the series. Terms with centre i in [begin, end) within
// [1, m), where the first tap falls before the start.
[[gnu::target_clones("avx2", "default")]] double sumReflectedStartTerms(const double* x, Index m,
                                                                        Index begin, Index end) {
    const Vec4 twice0 = {2.0 * x[0], 2.0 * x[0], 2.0 * x[0], 2.0 * x[0]};
    Vec4 s[4] = {};
    Index i = begin;
    for (; i + kLanes <= end; i += kLanes) {
        for (Index j = 0; j < 4; ++j) {
            const Index k = i + 4 * j;
            Vec4 mirrored, centre, ahead;
            load4(mirrored, x + (m - k - 3)); // x(m-k-3) .. x(m-k)
            mirrored = __builtin_shufflevector(mirrored, mirrored, 3, 2, 1, 0);
            load4(centre, x + k);
            load4(ahead, x + k + m);
            const Vec4 d = ((twice0 - mirrored) - 2.0 * centre) + ahead;
            s[j] += d * d;
        }
    }
    double tail[kLanes] = {};
    for (Index k = 0; i < end; ++i, ++k) {
        const double d = ((2.0 * x[0] - x[m - i]) - 2.0 * x[i]) + x[i + m];
        tail[k] = d * d;
    }
    return combineLanes(s, tail);
}

// The same at the far end: centres i in [begin, end) within [N-m, N-2], where the last tap
// x*(i+m) = 2x(N-1) - x(2N-2-i-m) falls past it.
[[gnu::target_clones("avx2", "default")]] double
sumReflectedEndTerms(const double* x, Index n, Index m, Index begin, Index end) {
    const double last2 = 2.0 * x[n - 1];
    const Vec4 twiceLast = {last2, last2, last2, last2};
    Vec4 s[4] = {};
    Index i = begin;
    for (; i + kLanes <= end; i += kLanes) {
        for (Index j = 0; j < 4; ++j) {
            const Index k = i + 4 * j;
            Vec4 behind, centre, mirrored;
            load4(behind, x + k - m);
            load4(centre, x + k);
            load4(mirrored, x + (2 * n - 5 - k - m)); // x(2N-2-(k+3)-m) .. x(2N-2-k-m)
            mirrored = __builtin_shufflevector(mirrored, mirrored, 3, 2, 1, 0);
            const Vec4 d = (behind - 2.0 * centre) + (twiceLast - mirrored);
            s[j] += d * d;
        }
    }
    double tail[kLanes] = {};
    for (Index k = 0; i < end; ++i, ++k) {
        const double d = (x[i - m] - 2.0 * x[i]) + (last2 - x[2 * n - 2 - i - m]);
        tail[k] = d * d;
    }
    return combineLanes(s, tail);
}

// TOTDEV's terms t in [begin, end), centre i = t + 1: the reflected start, OADEV's middle
// (m <= i <= N-1-m), the reflected end, added in that order. m <= (N-1)/2 (largestValidFactor),
// so no term reflects both taps.
double sumTotalTerms(const double* x, Index n, Index m, Index begin, Index end) {
    const Index first = begin + 1;
    const Index last = end + 1;
    const Index middle = std::clamp(m, first, last);
    const Index tail = std::clamp(n - m, middle, last);
    double s = 0.0;
    if (first < middle) {
        s += sumReflectedStartTerms(x, m, first, middle);
    }
    if (middle < tail) {
        s += sumSecondDifferences(x, m, middle - m, tail - m);
    }
    if (tail < last) {
        s += sumReflectedEndTerms(x, n, m, tail, last);
    }
    return s;
}

enum class Kernel { Second, Third, StridedSecond, StridedThird, Modified, Total };

struct Job {
    std::int64_t m = 0;
    Kernel kernel = Kernel::Second;
    const double* x = nullptr;
    Index n = 0; // phase points
    Index terms = 0;
    Index blockLength = 0; // terms per block
    Index blocks = 0;
    // MDEV: blocks per restart segment (a power of two), whose first term is summed directly and
    // whose later blocks continue from the one before.
    Index segmentBlocks = 1;
    std::vector<double> sums; // one per block
};

// z carries MDEV's running term from one block of a segment to the next.
double runKernel(const Job& job, Index block, Index begin, Index end, double& z) {
    const auto m = static_cast<Index>(job.m);
    switch (job.kernel) {
    case Kernel::Second:
        return sumSecondDifferences(job.x, m, begin, end);
    case Kernel::Third:
        return sumThirdDifferences(job.x, m, begin, end);
    case Kernel::StridedSecond:
        return sumStridedSecondDifferences(job.x, m, begin, end);
    case Kernel::StridedThird:
        return sumStridedThirdDifferences(job.x, m, begin, end);
    case Kernel::Modified:
        return sumModifiedTerms(job.x, m, begin, end, block % job.segmentBlocks == 0,
                                end < job.terms, z);
    case Kernel::Total:
        return sumTotalTerms(job.x, job.n, m, begin, end);
    }
    return 0.0;
}

void runFourBlocks(Job* four, Index block) {
    const Index begin = block * four[0].blockLength;
    double sums[4];
    sumSecondDifferencesFour(four[0].x, static_cast<Index>(four[0].m), begin,
                             begin + four[0].blockLength, sums);
    for (Index k = 0; k < 4; ++k) {
        four[k].sums[block] = sums[k];
    }
}

void runBlock(Job& job, Index block, double& z) {
    const Index begin = block * job.blockLength;
    const Index end = std::min(job.terms, begin + job.blockLength);
    job.sums[block] = runKernel(job, block, begin, end, z);
}

// Number of terms of the full estimate ("n" as Stable32 reports it).
std::int64_t termCount(Statistic statistic, std::int64_t m, std::int64_t n) {
    switch (statistic) {
    case Statistic::Adev:
        return (n - 1) / m - 1;
    case Statistic::Oadev:
        return n - 2 * m;
    case Statistic::Mdev:
    case Statistic::Tdev:
        return n - 3 * m + 1;
    case Statistic::Hdev:
        return (n - 1) / m - 2;
    case Statistic::Ohdev:
        return n - 3 * m;
    case Statistic::Totdev:
        return n - 2;
    }
    return 0;
}

Job planJob(Statistic statistic, std::int64_t m, const double* x, Index phasePoints) {
    Job job;
    job.m = m;
    job.x = x;
    job.n = phasePoints;
    switch (statistic) {
    case Statistic::Adev:
        job.kernel = Kernel::StridedSecond;
        break;
    case Statistic::Oadev:
        job.kernel = Kernel::Second;
        break;
    case Statistic::Totdev:
        job.kernel = Kernel::Total;
        break;
    case Statistic::Mdev:
    case Statistic::Tdev:
        job.kernel = Kernel::Modified;
        break;
    case Statistic::Hdev:
        job.kernel = Kernel::StridedThird;
        break;
    case Statistic::Ohdev:
        job.kernel = Kernel::Third;
        break;
    }
    job.terms = static_cast<Index>(termCount(statistic, m, static_cast<std::int64_t>(phasePoints)));
    job.blockLength = kBlock;
    if (job.kernel == Kernel::Modified) {
        // Segments long against m keep the direct sum of each segment's first term cheap.
        const Index wanted = (64 * static_cast<Index>(m) + kBlock - 1) / kBlock;
        while (job.segmentBlocks < wanted) {
            job.segmentBlocks *= 2;
        }
    }
    job.blocks = (job.terms + job.blockLength - 1) / job.blockLength;
    job.sums.assign(job.blocks, 0.0);
    return job;
}

// Samples one block of a job reads beyond its first tap: its taps' span, plus the block.
Index tapSpan(const Job& job) {
    const auto m = static_cast<Index>(job.m);
    return (job.kernel == Kernel::Modified || job.kernel == Kernel::Third ? 3 * m : 2 * m) +
           job.blockLength;
}

// Consecutive jobs swept together, block by block, so that what one job's block reads is still
// in L2 for the next job's: jobs [first, last).
struct Tile {
    Index first = 0;
    Index last = 0;
    Index blocks = 0;
    Index itemBlocks = 1; // blocks per work item: the longest restart segment of its jobs
    Index cost = 0;       // terms of one item over all its jobs, for the order of the sweep
};

// True when the next job's taps start where the last one's end: OADEV and OHDEV at m and 2m
// read x[i + 2m] both (the last tap of one, the second of the other), so at one block the second
// read of that window comes from L1. An octave grid swept as one chain reads about one window per
// factor and block from memory instead of three (OADEV) or four (OHDEV).
bool chains(const Job& last, const Job& next) {
    return (last.kernel == Kernel::Second || last.kernel == Kernel::Third) &&
           next.kernel == last.kernel && next.blockLength == last.blockLength &&
           next.m == 2 * last.m;
}

// A tile's jobs share a kernel and a block length; their taps at one block must fit kTiledSpan
// together, or each job must chain onto the one before it. Small factors share one tile (their
// windows overlap); for the "all" grids, runs of neighbouring large factors do (each tap's
// windows overlap); octave factors chain. The strided kernels touch one sample in m and are
// never tiled.
std::vector<Tile> planTiles(const std::vector<Job>& jobs) {
    std::vector<Tile> tiles;
    for (Index j = 0; j < jobs.size();) {
        const Job& head = jobs[j];
        const bool overlapping =
            head.kernel != Kernel::StridedSecond && head.kernel != Kernel::StridedThird;
        const Index taps = head.kernel == Kernel::Modified || head.kernel == Kernel::Third ? 4 : 3;
        Tile tile{j, j + 1, head.blocks, head.segmentBlocks, head.blockLength};
        while (overlapping && tile.last < jobs.size()) {
            const Job& next = jobs[tile.last];
            if (next.kernel != head.kernel || next.blockLength != head.blockLength ||
                next.m < head.m) {
                break;
            }
            const auto spread = static_cast<Index>(next.m - head.m);
            const Index joint = taps * head.blockLength + taps * (taps - 1) / 2 * spread;
            if (std::min(tapSpan(next), joint) > kTiledSpan && !chains(jobs[tile.last - 1], next)) {
                break;
            }
            tile.blocks = std::max(tile.blocks, next.blocks);
            tile.itemBlocks = std::max(tile.itemBlocks, next.segmentBlocks);
            tile.cost += next.blockLength;
            ++tile.last;
        }
        tile.cost *= tile.itemBlocks;
        tiles.push_back(tile);
        j = tile.last;
    }
    // The dearest items first, so that the threads finish together.
    std::stable_sort(tiles.begin(), tiles.end(),
                     [](const Tile& a, const Tile& b) { return a.cost > b.cost; });
    return tiles;
}

// The sweep's work items, (tile, run of itemBlocks blocks), handed out one at a time from a shared
// counter: a thread that the machine preempts does fewer items instead of holding the others up
// at the join (on a loaded 2-core machine a fixed half each made the slower thread's time the
// result's). Each block's sum lands in its own slot, and MDEV's segments restart at fixed blocks,
// so results do not depend on which thread ran what.
class Sweep {
public:
    Sweep(std::vector<Job>& jobs, std::vector<Tile> tiles)
        : jobs_(jobs)
        , tiles_(std::move(tiles)) {
        starts_.reserve(tiles_.size() + 1);
        Index items = 0;
        for (const Tile& tile : tiles_) {
            starts_.push_back(items);
            items += (tile.blocks + tile.itemBlocks - 1) / tile.itemBlocks;
        }
        starts_.push_back(items);
    }

    void work() {
        const Index items = starts_.back();
        std::vector<double> running; // MDEV's z per job of the tile, carried along a segment
        for (Index item = next_.fetch_add(1, std::memory_order_relaxed); item < items;
             item = next_.fetch_add(1, std::memory_order_relaxed)) {
            const auto t = static_cast<Index>(
                std::upper_bound(starts_.begin(), starts_.end(), item) - starts_.begin() - 1);
            const Tile& tile = tiles_[t];
            const Index first = (item - starts_[t]) * tile.itemBlocks;
            const Index last = std::min(tile.blocks, first + tile.itemBlocks);
            running.assign(tile.last - tile.first, 0.0);
            for (Index block = first; block < last; ++block) {
                for (Index j = tile.first; j < tile.last;) {
                    if (fourAtOnce(j, tile.last, block)) {
                        runFourBlocks(&jobs_[j], block);
                        j += 4;
                        continue;
                    }
                    if (block < jobs_[j].blocks) {
                        runBlock(jobs_[j], block, running[j - tile.first]);
                    }
                    ++j;
                }
            }
        }
    }

private:
    // Jobs j..j+3 are OADEV at four consecutive factors, and this block is whole in each: one
    // pass gives all four block sums, reading x[i] once for them (9 loads per vector instead of
    // 12). Each sum is the one runBlock gives, bit for bit.
    [[nodiscard]] bool fourAtOnce(Index j, Index end, Index block) const noexcept {
        if (j + 4 > end || jobs_[j].kernel != Kernel::Second) {
            return false;
        }
        for (Index k = j; k < j + 4; ++k) {
            const Job& job = jobs_[k];
            if (job.kernel != Kernel::Second || job.m != jobs_[j].m + std::int64_t(k - j) ||
                job.blockLength != jobs_[j].blockLength ||
                (block + 1) * job.blockLength > job.terms) {
                return false;
            }
        }
        return true;
    }

    std::vector<Job>& jobs_;
    std::vector<Tile> tiles_;
    std::vector<Index> starts_;
    std::atomic<Index> next_{0};
};

unsigned threadCount(unsigned requested, Index work) {
    if (work < kParallelWork) {
        return 1;
    }
    const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
    return requested == 0 ? hardware : std::min(requested, 64u);
}

} // namespace

namespace {

// The sweep's threads first take what sideWork (when given) hands out, then the sweep's items;
// sideWorkPoints counts toward the decision to use threads.
std::vector<VariancePoint> sweepVariances(const PhaseSeries& series, Statistic statistic,
                                          std::span<const std::int64_t> factors, unsigned threads,
                                          const std::function<void()>& sideWork,
                                          std::size_t sideWorkPoints) {
    const std::span<const double> x = series.x();
    const Index n = x.size();
    const std::int64_t valid = largestValidFactor(statistic, n);
    for (const std::int64_t m : factors) {
        if (m < 1 || m > valid) {
            throw std::invalid_argument("averaging factor " + std::to_string(m) + " outside 1.." +
                                        std::to_string(valid) + " for " +
                                        std::string(statisticName(statistic)));
        }
    }
    std::vector<Job> jobs;
    jobs.reserve(factors.size());
    Index work = 0;
    for (const std::int64_t m : factors) {
        jobs.push_back(planJob(statistic, m, x.data(), n));
        work += jobs.back().terms;
    }
    const unsigned count = threadCount(threads, work + sideWorkPoints);
    Sweep sweep(jobs, planTiles(jobs));
    const auto worker = [&sweep, &sideWork] {
        if (sideWork) {
            sideWork();
        }
        sweep.work();
    };
    if (count == 1) {
        worker();
    } else {
        std::vector<std::thread> workers;
        workers.reserve(count - 1);
        for (unsigned t = 1; t < count; ++t) {
            workers.emplace_back(worker);
        }
        worker();
        for (std::thread& w : workers) {
            w.join();
        }
    }

    std::vector<VariancePoint> points;
    points.reserve(jobs.size());
    for (const Job& job : jobs) {
        double sum = 0.0;
        for (const double s : job.sums) {
            sum += s;
        }
        VariancePoint p;
        p.m = job.m;
        p.n = termCount(statistic, job.m, static_cast<std::int64_t>(n));
        const double perTau = series.perTau(job.m);
        const double scale = perTau * perTau / static_cast<double>(p.n);
        switch (statistic) {
        case Statistic::Adev:
        case Statistic::Oadev:
        case Statistic::Totdev:
            p.variance = sum * scale / 2.0;
            break;
        case Statistic::Hdev:
        case Statistic::Ohdev:
            p.variance = sum * scale / 6.0;
            break;
        case Statistic::Mdev:
        case Statistic::Tdev: {
            const double mm = static_cast<double>(job.m);
            p.variance = sum * scale / (2.0 * mm * mm);
            if (statistic == Statistic::Tdev) {
                // TVAR = tau^2 / 3 * MVAR (SP 1065 eq. 15).
                const double tau = mm * series.tau0();
                p.variance *= tau * tau / 3.0;
            }
            break;
        }
        }
        points.push_back(p);
    }
    return points;
}

} // namespace

std::vector<VariancePoint> computeVariances(const PhaseSeries& series, Statistic statistic,
                                            std::span<const std::int64_t> factors,
                                            unsigned threads) {
    return sweepVariances(series, statistic, factors, threads, {}, 0);
}

DeviationResult computeDeviation(const PhaseSeries& series, std::span<const std::int64_t> factors,
                                 const DeviationOptions& options) {
    std::vector<VariancePoint> variances;
    return computeDeviation(series, factors, options, variances);
}

DeviationResult computeDeviation(const PhaseSeries& series, std::span<const std::int64_t> factors,
                                 const DeviationOptions& options,
                                 std::vector<VariancePoint>& variances) {
    DeviationResult result;
    result.statistic = options.statistic;
    result.data = series.kind();
    result.tau0 = series.tau0();
    result.samples = series.inputSamples();
    result.confidence = options.confidence;
    if (!std::is_sorted(factors.begin(), factors.end())) {
        throw std::invalid_argument("averaging factors must be in ascending order");
    }
    // The noise identification's work shares the sweep's threads: they take its factors first
    // (a few large items), then the sweep's blocks, so both cores stay busy to the end.
    NoiseIdentifier noise(series, options.statistic, options.noiseCarryLimit);
    const bool intervals = options.confidence > 0.0;
    if (intervals) {
        noise.plan(factors);
    }
    variances = sweepVariances(series, options.statistic, factors, options.threads,
                               intervals ? std::function<void()>([&noise] { noise.work(); })
                                         : std::function<void()>(),
                               intervals ? noise.plannedWork() : 0);
    result.points.resize(variances.size());
    for (std::size_t i = 0; i < variances.size(); ++i) {
        const VariancePoint& v = variances[i];
        DeviationPoint& p = result.points[i];
        p.m = v.m;
        p.n = v.n;
        p.tau = static_cast<double>(v.m) * series.tau0();
        p.dev = std::sqrt(v.variance);
        if (intervals) {
            p.alpha = noise.identify(v.m); // in order: beyond the carry limit, alphas carry
        }
    }
    if (intervals) {
        // Each point's EDF and chi-square quantiles depend on that point alone; an "all" grid
        // has tens of thousands of them.
        const std::size_t count = result.points.size();
        const auto interval = [&](std::size_t i) {
            DeviationPoint& p = result.points[i];
            p.edf = equivalentDegreesOfFreedom(options.statistic, p.alpha, p.m, series.size());
            const ConfidenceInterval ci = deviationInterval(p.dev, p.edf, options.confidence);
            p.devLow = ci.low;
            p.devHigh = ci.high;
        };
        constexpr std::size_t kChunk = 256;
        const unsigned workers =
            count < 2 * kChunk ? 1u : threadCount(options.threads, kParallelWork);
        std::vector<std::exception_ptr> failed((count + kChunk - 1) / kChunk);
        io::parallelFor(failed.size(), workers, [&](std::size_t c) {
            try {
                for (std::size_t i = c * kChunk; i < std::min(count, (c + 1) * kChunk); ++i) {
                    interval(i);
                }
            } catch (...) {
                failed[c] = std::current_exception();
            }
        });
        for (const std::exception_ptr& e : failed) {
            if (e) {
                std::rethrow_exception(e); // the first point's error, as a serial loop gives
            }
        }
    }
    return result;
}

DeviationResult computeDeviation(std::span<const double> samples, DataKind kind, double tau0,
                                 const AveragingGrid& grid, const DeviationOptions& options,
                                 GridRange range) {
    const PhaseSeries series = kind == DataKind::Rate
                                   ? PhaseSeries::fromRate(samples, tau0, options.threads)
                                   : PhaseSeries::fromPhase(samples, tau0);
    const std::vector<std::int64_t> factors =
        averagingFactors(grid, options.statistic, series.size(), range);
    DeviationOptions run = options;
    if (grid.kind == AveragingGrid::Kind::Octave && run.noiseCarryLimit <= 0.0) {
        run.noiseCarryLimit = static_cast<double>(factors.back());
    }
    return computeDeviation(series, factors, run);
}

} // namespace imutester::allan
