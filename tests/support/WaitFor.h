#pragma once
// Polls a condition every 5 ms until it holds or the limit passes: for the suites that watch an
// acquisition session's threads.

#include <chrono>
#include <functional>
#include <thread>

namespace imutester::test {

// True once condition() holds; false when limit passed first.
inline bool waitFor(const std::function<bool()>& condition, std::chrono::milliseconds limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (!condition()) {
        if (std::chrono::steady_clock::now() > end) {
            return false;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
}

} // namespace imutester::test
