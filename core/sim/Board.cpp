#include "sim/Board.h"

#include "io/ShortestNumber.h"
#include "protocol/FrameV2.h"
#include "protocol/LineProtocol.h"
#include "protocol/Sample.h"
#include "protocol/UnitName.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>

namespace imutester::sim {
namespace {

__extension__ typedef unsigned __int128 Wide;

constexpr double kDeg = std::numbers::pi / 180.0;

// Noise figures of the GY-80's chips (typical values of their datasheets).
// ADXL345: about 0.75 LSB rms on x/y and 1.1 LSB on z at 100 Hz ODR (datasheet Rev. E, Table 1),
// i.e. densities near 410 and 600 ug/sqrt(Hz) over a bandwidth of ODR/2.
constexpr double kAccelDensityG[3] = {410e-6, 410e-6, 600e-6};
constexpr double kAccelBiasWalkG = 20e-6; // per sqrt(s): slow bias drift
// L3G4200D: rate noise density 0.03 dps/sqrt(Hz) (datasheet Table 4).
constexpr double kGyroDensityDps = 0.03;
constexpr double kGyroBiasWalkDps = 2e-3;
// HMC5883L: noise floor 2 milligauss, one standard deviation (datasheet, Specifications).
constexpr double kMagNoiseGauss = 2e-3;

std::uint64_t toNanoHz(double hz) {
    return static_cast<std::uint64_t>(std::llround(hz * 1e9));
}

double fromNanoHz(std::uint64_t nanoHz) {
    return static_cast<double>(nanoHz) * 1e-9;
}

double nearestOf(const std::vector<double>& rates, double hz) {
    double best = rates.front();
    for (const double r : rates) {
        if (std::fabs(std::log(r / hz)) < std::fabs(std::log(best / hz))) {
            best = r;
        }
    }
    return best;
}

std::int32_t quantise(double value, double lsb, std::int32_t low, std::int32_t high) {
    const double counts = std::nearbyint(value / lsb);
    return static_cast<std::int32_t>(
        std::clamp(counts, static_cast<double>(low), static_cast<double>(high)));
}

Eigen::Quaterniond fromPose(const Pose& pose) {
    return Eigen::AngleAxisd(pose.yawDeg * kDeg, Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(pose.pitchDeg * kDeg, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(pose.rollDeg * kDeg, Eigen::Vector3d::UnitX());
}

Pose toPose(const Eigen::Quaterniond& q) {
    const Eigen::Matrix3d r = q.toRotationMatrix();
    Pose pose;
    pose.pitchDeg = std::asin(std::clamp(-r(2, 0), -1.0, 1.0)) / kDeg;
    pose.rollDeg = std::atan2(r(2, 1), r(2, 2)) / kDeg;
    pose.yawDeg = std::atan2(r(1, 0), r(0, 0)) / kDeg;
    return pose;
}

std::vector<std::string_view> tokens(std::string_view line) {
    std::vector<std::string_view> out;
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == ',' || line[i] == '\t')) {
            ++i;
        }
        const std::size_t start = i;
        while (i < line.size() && line[i] != ' ' && line[i] != ',' && line[i] != '\t') {
            ++i;
        }
        if (i > start) {
            out.push_back(line.substr(start, i - start));
        }
    }
    return out;
}

bool number(std::string_view text, double& value) {
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    return ec == std::errc() && end == text.data() + text.size() && std::isfinite(value);
}

std::string upper(std::string_view text) {
    std::string out(text);
    for (char& c : out) {
        if (c >= 'a' && c <= 'z') {
            c = static_cast<char>(c - 'a' + 'A');
        }
    }
    return out;
}

} // namespace

Board::Board(const BoardConfig& config)
    : config_(config)
    , rng_(config.seed)
    , thermal_([&config] {
        ThermalConfig thermal = config.thermal;
        thermal.seed = config.seed;
        return thermal;
    }()) {
    config_.accelOdrHz = nearestAccelOdr(config.accelOdrHz);
    config_.gyroOdrHz = nearestGyroOdr(config.gyroOdrHz);
    config_.magOdrHz = nearestMagOdr(config.magOdrHz);
    config_.pollHz = std::clamp(config.pollHz, 0.1, 10000.0);
    pollNanoHz_ = toNanoHz(config_.pollHz);
    accel_.odrNanoHz = toNanoHz(config_.accelOdrHz);
    gyro_.odrNanoHz = toNanoHz(config_.gyroOdrHz);
    mag_.odrNanoHz = toNanoHz(config_.magOdrHz);
    // Per-board offsets: each chip's zero-g / zero-rate / hard-iron-free offsets.
    for (int k = 0; k < 3; ++k) {
        accel_.bias[k] = 0.02 * normal_(rng_);
        gyro_.bias[k] = 0.5 * normal_(rng_);
    }
}

double Board::nearestAccelOdr(double hz) {
    static const std::vector<double> rates = [] {
        std::vector<double> r;
        for (int k = 0; k < 16; ++k) {
            r.push_back(3200.0 / std::ldexp(1.0, k));
        }
        return r;
    }();
    return nearestOf(rates, std::max(hz, 1e-3));
}

double Board::nearestGyroOdr(double hz) {
    static const std::vector<double> rates{100.0, 200.0, 400.0, 800.0};
    return nearestOf(rates, std::max(hz, 1e-3));
}

double Board::nearestMagOdr(double hz) {
    static const std::vector<double> rates{0.75, 1.5, 3.0, 7.5, 15.0, 30.0, 75.0};
    return nearestOf(rates, std::max(hz, 1e-3));
}

Eigen::Vector3d Board::earthFieldGauss() {
    constexpr double inclination = 60.0 * kDeg;
    return {0.5 * std::cos(inclination), 0.0, -0.5 * std::sin(inclination)};
}

void Board::appendBanner(std::string& out) const {
    const protocol::ScaleFactors scale;
    std::string fields = "board=GY-80,fw=imutester-sim-1";
    fields += ",poll_hz=" + io::shortestNumber(config_.pollHz);
    fields +=
        ",accel=ADXL345,accel_range_g=16,accel_odr_hz=" + io::shortestNumber(config_.accelOdrHz);
    fields += ",accel_lsb_g=" + io::shortestNumber(scale.accelGPerLsb);
    fields +=
        ",gyro=L3G4200D,gyro_range_dps=250,gyro_odr_hz=" + io::shortestNumber(config_.gyroOdrHz);
    fields += ",gyro_lsb_dps=" + io::shortestNumber(scale.gyroDpsPerLsb);
    fields += ",mag=HMC5883L,mag_range_ga=1.3,mag_odr_hz=" + io::shortestNumber(config_.magOdrHz);
    fields += ",mag_lsb_gauss=" + io::shortestNumber(scale.magGaussPerLsb);
    fields += freshFlags_ ? ",fresh=on" : ",fresh=off";
    if (thermal_.enabled()) {
        fields += ",temp=bmp085+l3g4200d,temp_hz=1";
    }
    if (!config_.name.empty()) {
        fields += ",name=" + config_.name;
    }
    protocol::appendBanner(out, fields, protocol_);
    if (protocol_ == 2) {
        out += '\0';
    }
}

void Board::reply(std::string& out, bool ok, std::string_view text) const {
    protocol::appendReply(out, ok, text);
    if (protocol_ == 2) {
        out += '\0';
    }
}

std::uint64_t Board::nextPollUs() const noexcept {
    // Exact rational time of poll k since the epoch: k / poll rate.
    const Wide k = polls_ - epochPoll_;
    return epochUs_ + static_cast<std::uint64_t>(k * Wide{1'000'000'000'000'000} / pollNanoHz_);
}

double Board::currentTimeS() const noexcept {
    return static_cast<double>(lastPollUs_) * 1e-6;
}

void Board::advanceTo(std::uint64_t nowUs, std::string& out, std::vector<SentSample>* log) {
    // A planned handling due by now begins at its start's poll: the polls before it first.
    while (nextHandling_ < config_.handling.size()) {
        const PlannedHandling h = config_.handling[nextHandling_];
        const auto startUs =
            static_cast<std::uint64_t>(std::llround(std::max(0.0, h.startS) * 1e6));
        if (startUs > nowUs) {
            break;
        }
        while (nextPollUs() < startUs) {
            poll(out, log);
        }
        ++nextHandling_;
        handle(h.pose, h.seconds);
    }
    while (nextPollUs() <= nowUs) {
        poll(out, log);
    }
}

void Board::newEpoch() {
    // The new rates take effect at the next poll; each chip starts a fresh conversion.
    const std::uint64_t nextUs = nextPollUs();
    for (Sensor* s : {&accel_, &gyro_, &mag_}) {
        s->epochIndex = s->lastIndex + 1;
    }
    epochPoll_ = polls_;
    epochUs_ = nextUs;
}

void Board::poll(std::string& out, std::vector<SentSample>* log) {
    const std::uint64_t tUs = nextPollUs();
    const double tS = static_cast<double>(tUs) * 1e-6;
    const Wide k = polls_ - epochPoll_;
    const Eigen::Quaterniond q = orientationAt(tS);
    // Conversion index of each chip: floor(k * odr / poll), exact, so a chip polled at an integer
    // multiple of its ODR repeats each value exactly that many times.
    std::uint8_t fresh = 0;
    std::uint8_t bit = 1;
    for (Sensor* s : {&accel_, &gyro_, &mag_}) {
        const std::uint64_t index =
            s->epochIndex + static_cast<std::uint64_t>(k * s->odrNanoHz / pollNanoHz_);
        fresh |= index != s->lastIndex ? bit : 0; // the chip's data-ready bit
        bit = static_cast<std::uint8_t>(bit << 1);
        if (index != s->lastIndex) {
            const bool first = s->lastIndex == ~std::uint64_t{0};
            const double dt = first ? 0.0 : 1e9 / static_cast<double>(s->odrNanoHz);
            s->lastIndex = index;
            if (s == &accel_) {
                accel_.biasWalk += (config_.biasWalk ? kAccelBiasWalkG : 0.0) * std::sqrt(dt) *
                                   Eigen::Vector3d(normal_(rng_), normal_(rng_), normal_(rng_));
                convertAccel(accel_, tS, q);
            } else if (s == &gyro_) {
                gyro_.biasWalk += (config_.biasWalk ? kGyroBiasWalkDps : 0.0) * std::sqrt(dt) *
                                  Eigen::Vector3d(normal_(rng_), normal_(rng_), normal_(rng_));
                convertGyro(gyro_, tS);
            } else {
                convertMag(mag_, tS, q);
            }
        }
    }
    lastPollUs_ = tUs;
    SentSample sent;
    sent.seq = polls_;
    sent.tUs = tUs;
    sent.data.seq = static_cast<std::uint32_t>(polls_);
    sent.data.tUs = static_cast<std::uint32_t>(tUs);
    for (int a = 0; a < 3; ++a) {
        sent.data.counts[a] = accel_.counts[a];
        sent.data.counts[3 + a] = gyro_.counts[a];
        sent.data.counts[6 + a] = mag_.counts[a];
    }
    sent.data.fresh = freshFlags_ ? fresh : protocol::kNoFreshFlags;
    const std::size_t lineStart = out.size();
    if (protocol_ == 2) {
        protocol::appendFrame(out, sent.data);
    } else {
        protocol::appendDataLine(out, sent.data);
    }
    // --corrupt damages v1 lines in their own ways (docs/protocol.md); v2 frames are sent whole.
    if (protocol_ == 1 && config_.corruptFraction > 0.0 &&
        uniform_(rng_) < config_.corruptFraction) {
        corrupt(out, lineStart);
        sent.corrupted = true;
    }
    if (log != nullptr) {
        log->push_back(sent);
    }
    ++polls_;
    // About once a second the firmware reads its thermometers after a poll.
    if (thermal_.enabled() && tUs >= tempLines_ * 1'000'000) {
        temperatureLine(out, sent.seq, sent.tUs);
    }
}

void Board::temperatureLine(std::string& out, std::uint64_t seq, std::uint64_t tUs) {
    const double tS = static_cast<double>(tUs) * 1e-6;
    protocol::TemperatureLine line;
    line.seq = static_cast<std::uint32_t>(seq);
    line.tUs = static_cast<std::uint32_t>(tUs);
    line.bmpDeciC = thermal_.bmpDeciC(tempLines_, tS);
    line.gyroRaw = thermal_.gyroOutTemp(tS);
    protocol::appendTemperatureLine(out, line);
    if (protocol_ == 2) {
        out += '\0'; // a text line among the frames, like the banner (docs/protocol.md)
    }
    ++tempLines_;
}

void Board::convertAccel(Sensor& s, double tS, const Eigen::Quaterniond& q) {
    const protocol::ScaleFactors scale;
    // At rest an accelerometer measures the reaction to gravity: +1 g along world up.
    const Eigen::Vector3d specific = q.conjugate() * Eigen::Vector3d(0.0, 0.0, 1.0);
    const double bandwidth = fromNanoHz(s.odrNanoHz) / 2.0;
    for (int a = 0; a < 3; ++a) {
        const double noise = kAccelDensityG[a] * std::sqrt(bandwidth) * normal_(rng_);
        // Full resolution at +-16 g: 13 bits.
        const double bias = s.bias[a] + s.biasWalk[a] + thermal_.accelBiasG(a, tS);
        s.counts[a] = quantise(specific[a] + bias + noise, scale.accelGPerLsb, -4096, 4095);
    }
}

void Board::convertGyro(Sensor& s, double tS) {
    const protocol::ScaleFactors scale;
    const Eigen::Vector3d rate = angularRateDpsAt(tS);
    const double bandwidth = fromNanoHz(s.odrNanoHz) / 2.0;
    for (int a = 0; a < 3; ++a) {
        const double noise = kGyroDensityDps * std::sqrt(bandwidth) * normal_(rng_);
        const double bias = s.bias[a] + s.biasWalk[a] + thermal_.gyroBiasDps(a, tS);
        s.counts[a] = quantise(rate[a] + bias + noise, scale.gyroDpsPerLsb, -32768, 32767);
    }
}

void Board::convertMag(Sensor& s, double tS, const Eigen::Quaterniond& q) {
    const protocol::ScaleFactors scale;
    (void)tS;
    const Eigen::Vector3d field = q.conjugate() * earthFieldGauss();
    for (int a = 0; a < 3; ++a) {
        const double value = field[a] + kMagNoiseGauss * normal_(rng_);
        const std::int32_t counts = quantise(value, scale.magGaussPerLsb, -4096, 4096);
        // The HMC5883L reports -4096 on an axis that overflows its 12-bit range.
        s.counts[a] = (counts < -2048 || counts > 2047) ? -4096 : counts;
    }
}

bool Board::moving() const noexcept {
    return moveStartS_ >= 0.0 && currentTimeS() < moveStartS_ + config_.moveSeconds;
}

Eigen::Quaterniond Board::orientation() const {
    return orientationAt(currentTimeS());
}

Eigen::Quaterniond Board::orientationAt(double tS) const {
    if (moveStartS_ < 0.0 || config_.moveSeconds <= 0.0 ||
        tS >= moveStartS_ + config_.moveSeconds) {
        return to_;
    }
    const double s = std::clamp((tS - moveStartS_) / config_.moveSeconds, 0.0, 1.0);
    return from_.slerp(s, to_);
}

Eigen::Vector3d Board::angularRateDpsAt(double tS) const {
    if (moveStartS_ < 0.0 || config_.moveSeconds <= 0.0 || tS < moveStartS_ ||
        tS >= moveStartS_ + config_.moveSeconds) {
        return Eigen::Vector3d::Zero();
    }
    // slerp turns at a constant rate about a fixed axis of the body frame.
    Eigen::Quaterniond delta = from_.conjugate() * to_;
    if (delta.w() < 0.0) {
        delta.coeffs() = -delta.coeffs();
    }
    const Eigen::AngleAxisd turn(delta);
    return turn.axis() * (turn.angle() / kDeg / config_.moveSeconds);
}

void Board::setPose(const Pose& pose) {
    from_ = orientation();
    to_ = fromPose(pose);
    moveStartS_ = static_cast<double>(nextPollUs()) * 1e-6;
}

void Board::handle(const Pose& pose, double seconds) {
    // The orientation now, under the move in progress's own duration, before it changes.
    const Eigen::Quaterniond now = orientation();
    config_.moveSeconds = seconds;
    from_ = now;
    to_ = fromPose(pose);
    moveStartS_ = static_cast<double>(nextPollUs()) * 1e-6;
}

Pose Board::randomPose() {
    // Uniform on SO(3): a normalised 4-vector of independent normals.
    Eigen::Quaterniond q(normal_(rng_), normal_(rng_), normal_(rng_), normal_(rng_));
    q.normalize();
    const Pose pose = toPose(q);
    setPose(pose);
    return pose;
}

void Board::corrupt(std::string& out, std::size_t lineStart) {
    // Damages one line and only that line: its newline stays, no byte becomes a newline or a
    // leading '#', so a reader loses exactly this line and counts it as malformed.
    const std::size_t length = out.size() - lineStart - 1; // without '\n'
    const auto pick = [&](std::size_t n) {
        return static_cast<std::size_t>(uniform_(rng_) * static_cast<double>(n)) % n;
    };
    switch (pick(5)) {
    case 0: { // a flipped bit in the body (not its first byte): the checksum catches it
        const std::size_t at = lineStart + 1 + pick(out.rfind('*') - lineStart - 1);
        char c = static_cast<char>(out[at] ^ (1 << pick(7)));
        if (c == '\n' || c == '\r' || c == '\0') {
            c = '?';
        }
        out[at] = c == out[at] ? '?' : c;
        break;
    }
    case 1: // cut short: bytes lost in the middle of the line
        out.erase(lineStart + 3 + pick(length - 4), std::string::npos);
        out += '\n';
        break;
    case 2: { // line noise: binary garbage instead of the line
        const std::size_t n = 3 + pick(length);
        out.erase(lineStart);
        for (std::size_t i = 0; i < n; ++i) {
            out += static_cast<char>(0x80 + pick(0x7f));
        }
        out += '\n';
        break;
    }
    case 3: // a run of noise that makes the line too long
        out.insert(lineStart + 2, protocol::kMaxLineBytes + pick(200), '7');
        break;
    default: { // a letter in a number, with a checksum that matches
        const std::size_t body = out.rfind('*');
        out[lineStart + 2 + pick(body - lineStart - 2)] = 'x';
        out.erase(body);
        protocol::appendChecksum(out, lineStart);
        break;
    }
    }
}

std::string Board::odrReply(const char* sensor, double hz) const {
    return std::string("ODR,") + sensor + "," + io::shortestNumber(hz);
}

void Board::nameCommand(const std::vector<std::string_view>& words, std::string& out) {
    if (words.size() == 1) {
        reply(out, true, "NAME," + config_.name);
        return;
    }
    if (words.size() > 2) {
        reply(out, false, "NAME,one word expected");
        return;
    }
    if (const std::string problem = protocol::unitNameProblem(words[1]); !problem.empty()) {
        reply(out, false, "NAME," + problem);
        return;
    }
    config_.name = std::string(words[1]);
    reply(out, true, "NAME," + config_.name);
}

void Board::command(std::string_view line, std::string& out) {
    if (const std::size_t star = line.rfind('*'); star != std::string_view::npos) {
        line = line.substr(0, star);
    }
    while (!line.empty() && (line.back() == '\r' || line.back() == '\n' || line.back() == ' ')) {
        line.remove_suffix(1);
    }
    const std::vector<std::string_view> words = tokens(line);
    if (words.empty()) {
        return;
    }
    const std::string verb = upper(words[0]);
    double value = 0.0;
    if (verb == "ID" && words.size() == 1) {
        appendBanner(out);
    } else if (verb == "NAME") {
        nameCommand(words, out);
    } else if (verb == "RATE" && words.size() == 2 && number(words[1], value)) {
        if (value < 0.1 || value > 10000.0) {
            reply(out, false, "RATE,out of range 0.1..10000 Hz");
            return;
        }
        newEpoch();
        config_.pollHz = value;
        pollNanoHz_ = toNanoHz(value);
        reply(out, true, "RATE," + io::shortestNumber(value));
    } else if (verb == "ODR" && words.size() == 3 && number(words[2], value) && value > 0.0) {
        const std::string which = upper(words[1]);
        Sensor* sensor = nullptr;
        double chosen = 0.0;
        if (which == "ACCEL") {
            chosen = config_.accelOdrHz = nearestAccelOdr(value);
            sensor = &accel_;
        } else if (which == "GYRO") {
            chosen = config_.gyroOdrHz = nearestGyroOdr(value);
            sensor = &gyro_;
        } else if (which == "MAG") {
            chosen = config_.magOdrHz = nearestMagOdr(value);
            sensor = &mag_;
        } else {
            reply(out, false, "ODR,unknown sensor (ACCEL, GYRO or MAG)");
            return;
        }
        newEpoch();
        sensor->odrNanoHz = toNanoHz(chosen);
        reply(out, true, odrReply(which.c_str(), chosen));
    } else if (verb == "PROTO" && words.size() == 2 && (words[1] == "1" || words[1] == "2")) {
        protocol_ = words[1] == "2" ? 2 : 1; // this reply already in the new framing
        reply(out, true, protocol_ == 2 ? "PROTO,2" : "PROTO,1");
    } else if (verb == "PROTO") {
        reply(out, false, "PROTO,expected 1 or 2");
    } else if (verb == "FRESH" && words.size() == 2 &&
               (upper(words[1]) == "ON" || upper(words[1]) == "OFF")) {
        freshFlags_ = upper(words[1]) == "ON";
        reply(out, true, freshFlags_ ? "FRESH,ON" : "FRESH,OFF");
    } else if (verb == "FRESH") {
        reply(out, false, "FRESH,expected ON or OFF");
    } else if (verb == "POSE" && words.size() == 2 && upper(words[1]) == "RANDOM") {
        const Pose pose = randomPose();
        reply(out, true,
              "POSE," + io::shortestNumber(pose.rollDeg) + "," + io::shortestNumber(pose.pitchDeg) +
                  "," + io::shortestNumber(pose.yawDeg));
    } else if (verb == "POSE" && words.size() == 4) {
        Pose pose;
        if (!number(words[1], pose.rollDeg) || !number(words[2], pose.pitchDeg) ||
            !number(words[3], pose.yawDeg)) {
            reply(out, false, "POSE,expected ROLL PITCH YAW in degrees");
            return;
        }
        setPose(pose);
        reply(out, true,
              "POSE," + io::shortestNumber(pose.rollDeg) + "," + io::shortestNumber(pose.pitchDeg) +
                  "," + io::shortestNumber(pose.yawDeg));
    } else {
        std::string word;
        for (const char c : words[0].substr(0, 32)) {
            word += (c > 0x20 && c < 0x7f && c != '*') ? c : '?';
        }
        reply(out, false, "unknown command: " + word);
    }
}

} // namespace imutester::sim
