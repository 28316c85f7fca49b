#pragma once

#include "protocol/LineProtocol.h"
#include "sim/ThermalModel.h"

#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace imutester::sim {

// A board orientation: roll about x, then pitch about y, then yaw about z, in degrees
// (R = Rz(yaw) Ry(pitch) Rx(roll), body to world).
struct Pose {
    double rollDeg = 0.0;
    double pitchDeg = 0.0;
    double yawDeg = 0.0;
};

// A handling planned ahead (issue 26): from startS of device time the board turns to pose over
// seconds (Board::handle), as imutester-sim --handle START:END does on its pseudo-terminal.
struct PlannedHandling {
    double startS = 0.0;
    double seconds = 1.0;
    Pose pose{};
};

// The simulated board's settings at power-up.
struct BoardConfig {
    double pollHz = 1000.0;    // how often the microcontroller reads the three sensors
    double accelOdrHz = 800.0; // ADXL345 output data rate (3200 / 2^k Hz)
    double gyroOdrHz = 800.0;  // L3G4200D output data rate (100, 200, 400, 800 Hz)
    double magOdrHz = 15.0;    // HMC5883L output data rate (0.75 to 75 Hz)
    std::uint64_t seed = 1;
    double corruptFraction = 0.0; // fraction of data lines damaged on the wire
    double moveSeconds = 0.5;     // duration of the "moving" phase when the pose changes
    std::string name{}; // the unit name (NAME command, banner name=); empty: none. Kept in
                        // memory only: the firmware's EEPROM side is not modelled here.
    // The temperature model (issue 26; off by default). Its seed is the board's. When on, the
    // biases follow it and the board sends a T line about once a simulated second.
    ThermalConfig thermal{};
    bool biasWalk = true; // the gyro's and accelerometer's bias random walk (false: none)
    // Handlings in the order of their starts, done by advanceTo (the in-process board of the
    // window's tests, serial::SimulatedTransport, is handled so; none by default).
    std::vector<PlannedHandling> handling{};
};

// One data line as the board sent it, for the simulator's own log.
struct SentSample {
    protocol::DataLine data;
    std::uint64_t seq = 0; // counter and time before 32-bit wrapping
    std::uint64_t tUs = 0;
    bool corrupted = false;
};

// The IMUTester board (GY-80 on a microcontroller) as a model: it produces protocol v1 lines for
// simulated time and obeys host commands. Each sensor converts at its own output data rate and
// the microcontroller polls all three at the polling rate, so a sensor polled faster than its ODR
// repeats its last value (sample and hold), exactly as the real chips' output registers do.
// Qt-free and pty-free: imutester-sim and the GUI's in-process board both drive it.
// Not thread-safe: one owner calls everything.
class Board {
public:
    explicit Board(const BoardConfig& config);

    // Appends the banner line (also the reply to the ID command).
    void appendBanner(std::string& out) const;
    // Appends the lines of every poll due at or before simulated time nowUs; log (if given)
    // receives each data line as sent.
    void advanceTo(std::uint64_t nowUs, std::string& out, std::vector<SentSample>* log = nullptr);
    // Obeys one host command line (see docs/protocol.md); appends the reply.
    void command(std::string_view line, std::string& out);

    // Starts a move to pose (through a moving phase of config().moveSeconds).
    void setPose(const Pose& pose);
    // Handling (issue 26): a move to pose over `seconds` from now, as a hand turns the board
    // (the gyro reads the turn, gravity and the earth field rotate); later moves take as long.
    void handle(const Pose& pose, double seconds);
    // Picks a uniformly random orientation and moves there; returns it.
    Pose randomPose();

    [[nodiscard]] std::uint64_t nextPollUs() const noexcept;
    [[nodiscard]] std::uint64_t polls() const noexcept { return polls_; }
    // The protocol in force: 1 text lines, 2 binary frames (PROTO 2); and whether the samples
    // carry fresh flags (FRESH ON).
    [[nodiscard]] int protocolVersion() const noexcept { return protocol_; }
    [[nodiscard]] bool freshFlags() const noexcept { return freshFlags_; }
    [[nodiscard]] bool moving() const noexcept;
    [[nodiscard]] const BoardConfig& config() const noexcept { return config_; }
    [[nodiscard]] const ThermalModel& thermal() const noexcept { return thermal_; }
    // T lines sent so far.
    [[nodiscard]] std::uint64_t temperatureLines() const noexcept { return tempLines_; }
    // The true orientation now (body to world).
    [[nodiscard]] Eigen::Quaterniond orientation() const;

    // The local earth field: 0.5 gauss, inclination 60 degrees (world frame x north, z up).
    [[nodiscard]] static Eigen::Vector3d earthFieldGauss();
    // Nearest output data rate each chip supports.
    [[nodiscard]] static double nearestAccelOdr(double hz);
    [[nodiscard]] static double nearestGyroOdr(double hz);
    [[nodiscard]] static double nearestMagOdr(double hz);

private:
    struct Sensor {
        std::uint64_t odrNanoHz = 0;
        std::uint64_t epochIndex = 0; // conversion index at the current epoch
        std::uint64_t lastIndex = ~std::uint64_t{0};
        std::array<std::int32_t, 3> counts{};
        Eigen::Vector3d bias = Eigen::Vector3d::Zero();
        Eigen::Vector3d biasWalk = Eigen::Vector3d::Zero();
    };

    void poll(std::string& out, std::vector<SentSample>* log);
    // A reply or banner for the protocol in force (v2: a zero byte after the line).
    void reply(std::string& out, bool ok, std::string_view text) const;
    void nameCommand(const std::vector<std::string_view>& words, std::string& out);
    void newEpoch();
    void convertAccel(Sensor& s, double tS, const Eigen::Quaterniond& q);
    void convertGyro(Sensor& s, double tS);
    void convertMag(Sensor& s, double tS, const Eigen::Quaterniond& q);
    [[nodiscard]] Eigen::Quaterniond orientationAt(double tS) const;
    [[nodiscard]] Eigen::Vector3d angularRateDpsAt(double tS) const;
    [[nodiscard]] double currentTimeS() const noexcept;
    void corrupt(std::string& out, std::size_t lineStart);
    void temperatureLine(std::string& out, std::uint64_t seq, std::uint64_t tUs);
    [[nodiscard]] std::string odrReply(const char* sensor, double hz) const;

    BoardConfig config_;
    std::mt19937_64 rng_;
    std::normal_distribution<double> normal_{0.0, 1.0};
    std::uniform_real_distribution<double> uniform_{0.0, 1.0};
    std::uint64_t pollNanoHz_ = 0;
    std::uint64_t polls_ = 0; // polls made so far (the next one's index)
    int protocol_ = 1;
    bool freshFlags_ = false;
    std::uint64_t epochPoll_ = 0;  // poll index where the current rates took effect
    std::uint64_t epochUs_ = 0;    // its time
    std::uint64_t lastPollUs_ = 0; // time of the last poll made
    Sensor accel_, gyro_, mag_;
    Eigen::Quaterniond from_ = Eigen::Quaterniond::Identity();
    Eigen::Quaterniond to_ = Eigen::Quaterniond::Identity();
    double moveStartS_ = -1.0;
    ThermalModel thermal_;
    std::uint64_t tempLines_ = 0;  // T lines sent: the next reading's index
    std::size_t nextHandling_ = 0; // the next of config_.handling to begin
};

} // namespace imutester::sim
