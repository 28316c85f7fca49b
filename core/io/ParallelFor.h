#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace imutester::io {

// Runs body(i) for every i in [0, count) on up to `workers` threads, this one included. Each
// thread takes the next index from a shared counter, so items of unequal cost still finish
// together; the order in which indices run is not fixed, so body writes its result to slot i.
// body must not throw (catch inside it). Returns when every index has run.
template <class Body> void parallelFor(std::size_t count, unsigned workers, const Body& body) {
    std::atomic<std::size_t> next{0};
    const auto run = [&] {
        for (std::size_t i = next++; i < count; i = next++) {
            body(i);
        }
    };
    const std::size_t threads = std::min<std::size_t>(std::max(1u, workers), count);
    std::vector<std::jthread> pool;
    for (std::size_t t = 1; t < threads; ++t) {
        pool.emplace_back(run);
    }
    run();
}

} // namespace imutester::io
