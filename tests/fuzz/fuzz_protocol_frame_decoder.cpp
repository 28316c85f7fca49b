// libFuzzer target for protocol v2 (core/protocol/FrameV2.h): arbitrary bytes, split at
// arbitrary points, through the decoder after the reply that switches it to frames, and through
// decodeFrame alone. Properties checked besides "no crash, no UB": the counter stays strictly
// increasing, every decoded frame encodes back to the same bytes, the damaged bytes are counted
// as at most one frame per 16 bytes, and every byte is accounted for.
#include "protocol/FrameV2.h"
#include "protocol/LineProtocol.h"
#include "protocol/StreamDecoder.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>
#include <string_view>

namespace {

using namespace imutester::protocol;

struct CheckingSink final : DecoderSink {
    bool haveLast = false;
    std::uint64_t lastSeq = 0;
    void sample(const Sample& s) override {
        if (haveLast && s.seq <= lastSeq) {
            std::abort();
        }
        haveLast = true;
        lastSeq = s.seq;
    }
};

void checkFrame(std::span<const std::uint8_t> encoded) {
    DataLine data;
    if (decodeFrame(encoded, data) != FrameError::None) {
        return;
    }
    std::string again;
    appendFrame(again, data);
    if (again.size() != kFrameWireBytes ||
        std::string_view(again).substr(0, kFrameEncodedBytes) !=
            std::string_view(reinterpret_cast<const char*>(encoded.data()), encoded.size())) {
        std::abort(); // one frame, one encoding
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
    if (size == 0) {
        return 0;
    }
    const std::size_t chunk = 1 + bytes[0] % 67;
    const std::string_view input(reinterpret_cast<const char*>(bytes + 1), size - 1);
    std::string prefix;
    appendReply(prefix, true, "PROTO,2");

    CheckingSink sink;
    StreamDecoder decoder(sink);
    decoder.connectionStarted();
    decoder.feed(prefix);
    for (std::size_t i = 0; i < input.size(); i += chunk) {
        decoder.feed(input.substr(i, chunk));
    }
    decoder.connectionEnded();
    const DecoderCounters& c = decoder.counters();
    // Every zero ends a frame, whole or damaged, and every newline a text line: a damaged
    // stretch counts once per delimiter at most (besides one per 16 bytes of a long stretch).
    const auto zeros = static_cast<std::uint64_t>(std::count(input.begin(), input.end(), '\0'));
    if (c.bytes != prefix.size() + input.size() || c.frames > input.size() / kFrameEncodedBytes ||
        c.malformed.total() > c.lines + 1 + zeros + input.size() / 16) {
        std::abort();
    }
    for (std::size_t i = 0; i + kFrameEncodedBytes <= input.size(); i += kFrameEncodedBytes) {
        checkFrame(std::span(bytes + 1 + i, kFrameEncodedBytes));
    }
    return 0;
}
