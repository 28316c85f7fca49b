#pragma once
// A serial::Transport for the acquisition suites: plays back bytes in small pieces (37 at a time,
// so lines arrive cut), then hangs up (the port vanishes) or goes quiet. Keeps what the session
// writes to it.

#include "serial/SerialError.h"
#include "serial/Transport.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <thread>

namespace imutester::test {

class ScriptedTransport final : public serial::Transport {
public:
    ScriptedTransport(std::string bytes, bool hangUp)
        : bytes_(std::move(bytes))
        , hangUp_(hangUp) {}
    std::size_t read(std::span<char> buffer, std::chrono::milliseconds timeout) override {
        if (offset_ == bytes_.size()) {
            if (hangUp_) {
                throw serial::SerialError(serial::SerialErrorKind::Vanished,
                                          "lost scripted port: unplugged");
            }
            std::this_thread::sleep_for(timeout);
            return 0;
        }
        const std::size_t n = std::min({buffer.size(), bytes_.size() - offset_, std::size_t{37}});
        std::memcpy(buffer.data(), bytes_.data() + offset_, n);
        offset_ += n;
        return n;
    }
    void write(std::string_view bytes, std::chrono::milliseconds) override { written += bytes; }
    std::string description() const override { return "scripted port"; }

    std::string written; // what the session sent to the board

private:
    std::string bytes_;
    std::size_t offset_ = 0;
    bool hangUp_;
};

} // namespace imutester::test
