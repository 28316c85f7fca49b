#include "analysis/Motion.h"

#include "io/InputError.h"
#include "io/JsonWriter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace imutester::analysis {
namespace {

// A robust scale: the median absolute deviation times 1.4826 (the standard deviation of a
// normal law), over at most 200000 of the values (evenly spaced).
double medianOf(std::vector<double> v) {
    if (v.empty()) {
        return 0.0;
    }
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

std::vector<double> sampled(std::span<const double> v, const std::vector<char>* keep = nullptr) {
    constexpr std::size_t kMost = 200000;
    const std::size_t step = std::max<std::size_t>(1, v.size() / kMost);
    std::vector<double> out;
    out.reserve(v.size() / step + 1);
    for (std::size_t i = 0; i < v.size(); i += step) {
        if (keep == nullptr || (*keep)[i] != 0) {
            out.push_back(v[i]);
        }
    }
    return out;
}

double robustScale(std::span<const double> v, double centre,
                   const std::vector<char>* keep = nullptr) {
    std::vector<double> d = sampled(v, keep);
    for (double& x : d) {
        x = std::fabs(x - centre);
    }
    return 1.4826 * medianOf(std::move(d));
}

// The scatter of one block mean, from the first differences (slow motion barely moves them):
// MAD / sqrt(2); their RMS when more than half of them are zero (coarse quantisation).
double blockNoise(std::span<const double> blocks) {
    if (blocks.size() < 3) {
        return 0.0;
    }
    std::vector<double> diff(blocks.size() - 1);
    for (std::size_t j = 1; j < blocks.size(); ++j) {
        diff[j - 1] = blocks[j] - blocks[j - 1];
    }
    double noise = robustScale(diff, 0.0) / std::sqrt(2.0);
    if (noise > 0.0) {
        return noise;
    }
    double sum = 0.0;
    for (const double d : diff) {
        sum += d * d;
    }
    return std::sqrt(sum / static_cast<double>(diff.size()) / 2.0);
}

// Block means of samples, `block` samples each (the last block may be shorter).
std::vector<double> blockMeans(std::span<const double> samples, std::size_t block) {
    std::vector<double> out((samples.size() + block - 1) / block);
    for (std::size_t j = 0; j < out.size(); ++j) {
        const std::size_t end = std::min(samples.size(), (j + 1) * block);
        double sum = 0.0;
        for (std::size_t i = j * block; i < end; ++i) {
            sum += samples[i];
        }
        out[j] = sum / static_cast<double>(end - j * block);
    }
    return out;
}

// Block means of rows [first, end) of a channel: its values, or its store column read 64 Ki
// rows at a time.
std::vector<double> blockMeans(const Channel& c, std::size_t first, std::size_t end,
                               std::size_t block) {
    if (c.values) {
        return blockMeans(std::span<const double>(*c.values).subspan(first, end - first), block);
    }
    std::vector<double> out;
    out.reserve((end - first) / block + 1);
    const std::size_t piece = ((std::size_t{1} << 16) / block + 1) * block;
    std::vector<double> buffer;
    for (std::size_t at = first; at < end; at += piece) {
        buffer.resize(std::min(piece, end - at));
        c.store->read(static_cast<std::size_t>(c.column), at, std::span<double>(buffer));
        for (double& v : buffer) {
            v *= c.scale;
        }
        const std::vector<double> means = blockMeans(buffer, block);
        out.insert(out.end(), means.begin(), means.end());
    }
    return out;
}

// Centred moving means over `window` blocks (shortened at the ends) and their counts.
struct Smoothed {
    std::vector<double> mean;
    std::vector<double> count;
};

Smoothed movingMean(const std::vector<double>& x, std::size_t window) {
    std::vector<double> prefix(x.size() + 1, 0.0);
    for (std::size_t j = 0; j < x.size(); ++j) {
        prefix[j + 1] = prefix[j] + x[j];
    }
    Smoothed s{std::vector<double>(x.size()), std::vector<double>(x.size())};
    const std::size_t half = window / 2;
    for (std::size_t j = 0; j < x.size(); ++j) {
        const std::size_t lo = j >= half ? j - half : 0;
        const std::size_t hi = std::min(x.size(), lo + window);
        s.count[j] = static_cast<double>(hi - lo);
        s.mean[j] = (prefix[hi] - prefix[lo]) / s.count[j];
    }
    return s;
}

// A sensor's axes as block means, with each block mean's noise.
struct BlockAxes {
    std::vector<std::vector<double>> axes;
    std::vector<double> noise;
};

// The deviation of smoothed values from their still value (the median), in units of the
// scatter a still stretch shows: the noise of a window's mean, or the still stretches' own
// scatter when larger (drift, or a signal that is no white noise: found in a second pass,
// without the windows that moved in the first, or over all of them when nearly all moved). An
// axis that never changes (a stuck or constant column) tells nothing and is left out.
std::vector<double> deviationScore(const std::vector<std::vector<double>>& values,
                                   const std::vector<double>& counts,
                                   const std::vector<double>& noise, double leaveScore,
                                   double relativeFloor = 0.0,
                                   const std::vector<double>& stillValue = {}) {
    const std::size_t n = counts.size();
    std::vector<double> centre = stillValue;
    for (std::size_t k = centre.size(); k < values.size(); ++k) {
        centre.push_back(medianOf(sampled(values[k])));
    }
    std::vector<double> floor(values.size(), 0.0);
    for (std::size_t k = 0; k < values.size(); ++k) {
        floor[k] = relativeFloor * std::fabs(centre[k]);
    }
    std::vector<double> spread = floor;
    std::vector<double> score(n, 0.0);
    for (int pass = 0; pass < 2; ++pass) {
        for (std::size_t j = 0; j < n; ++j) {
            double sum = 0.0;
            for (std::size_t k = 0; k < values.size(); ++k) {
                if (noise[k] <= 0.0) {
                    continue;
                }
                const double var = std::max(noise[k] * noise[k] / counts[j], spread[k] * spread[k]);
                const double d = values[k][j] - centre[k];
                sum += d * d / var;
            }
            score[j] = sum;
        }
        if (pass == 0) {
            std::vector<char> still(n);
            for (std::size_t j = 0; j < n; ++j) {
                still[j] = score[j] < leaveScore ? 1 : 0;
            }
            const auto stillCount =
                static_cast<std::size_t>(std::count(still.begin(), still.end(), 1));
            if (stillCount * 10 < n) {
                std::fill(still.begin(), still.end(), 1);
            }
            for (std::size_t k = 0; k < values.size(); ++k) {
                spread[k] = std::max(floor[k], robustScale(values[k], centre[k], &still));
            }
        }
    }
    return score;
}

// The value q of the way along v's sorted values (0: the least, 1: the greatest).
double quantileOf(std::vector<double> v, double q) {
    if (v.empty()) {
        return 0.0;
    }
    const auto at = v.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), at, v.end());
    return *at;
}

// A gyroscope's still value per axis, robust to a recording that moves most of the time (issue
// 26: a board turning one way for 60 % of it reads that rate at its median). A still board is
// quiet (its windows' scatter the noise's) and reads its bias; a moving one reads bias + rate.
// So: the windows of `window` blocks whose scatter is at most twice the quietest tenth's, of
// them the quarter that reads the least rate, their median per axis; then, three times, the
// median of the blocks that score as still about it (score < leaveScore), where they are at
// least a tenth of the recording. `still` gets those blocks. A turn at a constant rate that
// cancels the bias reads as still (no gyro alone can tell them apart).
std::vector<double> gyroStillValue(const BlockAxes& g,
                                   const std::vector<std::vector<double>>& means,
                                   const std::vector<double>& counts, std::size_t window,
                                   double leaveScore, std::vector<char>& still) {
    const std::size_t n = counts.size();
    const std::size_t axes = g.axes.size();
    std::vector<std::vector<double>> windowMean(axes);
    std::vector<double> scatter; // over the axes, in units of each axis's block noise
    for (std::size_t w = 0; (w + 1) * window <= n; ++w) {
        double sum = 0.0;
        for (std::size_t k = 0; k < axes; ++k) {
            const auto first = g.axes[k].begin() + static_cast<std::ptrdiff_t>(w * window);
            const double m =
                std::accumulate(first, first + static_cast<std::ptrdiff_t>(window), 0.0) /
                static_cast<double>(window);
            windowMean[k].push_back(m);
            const double unit = g.noise[k] > 0.0 ? g.noise[k] : 1.0;
            for (auto x = first; x != first + static_cast<std::ptrdiff_t>(window); ++x) {
                sum += (*x - m) * (*x - m) / (unit * unit);
            }
        }
        scatter.push_back(sum);
    }
    std::vector<double> centre(axes, 0.0);
    still.assign(n, 1);
    if (scatter.size() < 4) {
        for (std::size_t k = 0; k < axes; ++k) {
            centre[k] = medianOf(sampled(means[k]));
        }
        return centre;
    }
    const double quiet = 2.0 * quantileOf(scatter, 0.1);
    std::vector<std::size_t> quietWindows;
    std::vector<double> rate;
    for (std::size_t w = 0; w < scatter.size(); ++w) {
        if (scatter[w] <= quiet) {
            quietWindows.push_back(w);
            double sum = 0.0;
            for (std::size_t k = 0; k < axes; ++k) {
                sum += windowMean[k][w] * windowMean[k][w];
            }
            rate.push_back(sum);
        }
    }
    const double least = quantileOf(rate, 0.25);
    for (std::size_t k = 0; k < axes; ++k) {
        std::vector<double> chosen;
        for (std::size_t i = 0; i < quietWindows.size(); ++i) {
            if (rate[i] <= least) {
                chosen.push_back(windowMean[k][quietWindows[i]]);
            }
        }
        centre[k] = medianOf(std::move(chosen));
    }
    for (int pass = 0; pass < 3; ++pass) {
        std::vector<char> candidate(n, 0);
        for (std::size_t j = 0; j < n; ++j) {
            double sum = 0.0;
            for (std::size_t k = 0; k < axes; ++k) {
                if (g.noise[k] > 0.0) {
                    const double d = means[k][j] - centre[k];
                    sum += d * d * counts[j] / (g.noise[k] * g.noise[k]);
                }
            }
            candidate[j] = sum < leaveScore ? 1 : 0;
        }
        if (static_cast<std::size_t>(std::count(candidate.begin(), candidate.end(), 1)) * 10 < n) {
            break;
        }
        still = std::move(candidate);
        for (std::size_t k = 0; k < axes; ++k) {
            centre[k] = medianOf(sampled(g.axes[k], &still));
        }
    }
    return centre;
}

// Gyroscope: the rate of every axis against its still value (gyroStillValue). A block's scatter
// is its noise from the first differences, or the still blocks' own scatter about the still
// value when larger (a signal that is no white noise: differences tell nothing of its spread).
std::vector<double> gyroScore(const BlockAxes& g, std::size_t window, double leaveScore) {
    std::vector<std::vector<double>> means;
    std::vector<double> counts;
    for (const std::vector<double>& axis : g.axes) {
        Smoothed s = movingMean(axis, window);
        means.push_back(std::move(s.mean));
        counts = std::move(s.count);
    }
    std::vector<char> still;
    const std::vector<double> centre = gyroStillValue(g, means, counts, window, leaveScore, still);
    std::vector<double> noise = g.noise;
    for (std::size_t k = 0; k < g.axes.size(); ++k) {
        if (noise[k] > 0.0) {
            noise[k] = std::max(noise[k], robustScale(g.axes[k], centre[k], &still));
        }
    }
    return deviationScore(means, counts, noise, leaveScore, 0.0, centre);
}

// Accelerometer: the magnitude against its still value (a push, a bump), and the vector's
// change between the half windows before and after (gravity turning as the board turns).
std::vector<double> accelScore(const BlockAxes& a, std::size_t window, double leaveScore) {
    const std::size_t n = a.axes.front().size();
    std::vector<std::vector<double>> means;
    std::vector<double> counts;
    for (const std::vector<double>& axis : a.axes) {
        Smoothed s = movingMean(axis, window);
        means.push_back(std::move(s.mean));
        counts = std::move(s.count);
    }
    std::vector<double> magnitude(n, 0.0);
    for (std::size_t j = 0; j < n; ++j) {
        double sum = 0.0;
        for (const std::vector<double>& m : means) {
            sum += m[j] * m[j];
        }
        magnitude[j] = std::sqrt(sum);
    }
    // A block's scatter of the magnitude: the loudest axis's noise, or the blocks' own scatter
    // about the still magnitude when larger (as the gyroscope's).
    std::vector<double> blockMagnitude(n, 0.0);
    for (std::size_t j = 0; j < n; ++j) {
        double sum = 0.0;
        for (const std::vector<double>& axis : a.axes) {
            sum += axis[j] * axis[j];
        }
        blockMagnitude[j] = std::sqrt(sum);
    }
    double loudest = *std::max_element(a.noise.begin(), a.noise.end());
    if (loudest > 0.0) {
        loudest = std::max(loudest, robustScale(blockMagnitude, medianOf(sampled(blockMagnitude))));
    }
    // A sensor's magnitude differs from pose to pose by its biases and scale errors (the
    // simulated GY-80: 20 mg a axis): 1 % of its still value is taken as still.
    std::vector<double> score = deviationScore({magnitude}, counts, {loudest}, leaveScore, 0.01);
    // The change of the vector between the half windows before and after each block.
    const std::size_t half = std::max<std::size_t>(1, window / 2);
    std::vector<std::vector<double>> change;
    std::vector<double> changeNoise;
    for (std::size_t k = 0; k < a.axes.size(); ++k) {
        const std::vector<double>& axis = a.axes[k];
        std::vector<double> p(n + 1, 0.0);
        for (std::size_t j = 0; j < n; ++j) {
            p[j + 1] = p[j] + axis[j];
        }
        std::vector<double> c(n, 0.0);
        for (std::size_t j = half; j + half <= n; ++j) {
            c[j] = ((p[j + half] - p[j]) - (p[j] - p[j - half])) / static_cast<double>(half);
        }
        change.push_back(std::move(c));
        changeNoise.push_back(a.noise[k] * std::sqrt(2.0 / static_cast<double>(half)));
    }
    const std::vector<double> turned =
        deviationScore(change, std::vector<double>(n, 1.0), changeNoise, leaveScore);
    for (std::size_t j = 0; j < n; ++j) {
        score[j] = std::max(score[j], turned[j]);
    }
    return score;
}

// The moving segments of a score per block: runs above leaveScore that reach enterScore, in
// seconds, short ones dropped and close ones joined.
std::vector<TimeSegment> segmentsOf(const std::vector<double>& score, double blockS,
                                    std::size_t window, double durationS, const MotionOptions& o) {
    std::vector<TimeSegment> runs;
    std::size_t j = 0;
    while (j < score.size()) {
        if (score[j] < o.leaveScore) {
            ++j;
            continue;
        }
        const std::size_t start = j;
        bool entered = false;
        while (j < score.size() && score[j] >= o.leaveScore) {
            entered = entered || score[j] >= o.enterScore;
            ++j;
        }
        if (entered) {
            const double a = static_cast<double>(start) * blockS;
            const double b = std::min(durationS, static_cast<double>(j) * blockS);
            if (!runs.empty() && a - runs.back().endS < o.mergeStillS) {
                runs.back().endS = b;
            } else {
                runs.push_back({a, b});
            }
        }
    }
    // A movement shorter than the window cannot be told from a glitch (a step of one sample):
    // the window spreads any true one over its own length.
    const double shortest =
        std::max(o.minMoveS, static_cast<double>(window) * blockS * (1.0 - 1e-9));
    std::erase_if(runs, [&](const TimeSegment& s) { return s.seconds() < shortest; });
    return runs;
}

TimeSegment longestStillOf(const std::vector<TimeSegment>& moving, double durationS) {
    TimeSegment best{0.0, durationS};
    if (moving.empty()) {
        return best;
    }
    best = {0.0, moving.front().startS};
    for (std::size_t i = 0; i < moving.size(); ++i) {
        const TimeSegment gap{moving[i].endS,
                              i + 1 < moving.size() ? moving[i + 1].startS : durationS};
        if (gap.seconds() > best.seconds()) {
            best = gap;
        }
    }
    return best;
}

BlockAxes reduce(const MotionSensor& s, std::size_t block) {
    BlockAxes out;
    for (const std::span<const double> axis : s.axes) {
        out.axes.push_back(blockMeans(axis, block));
        out.noise.push_back(blockNoise(out.axes.back()));
    }
    return out;
}

MotionReport detect(const BlockAxes& accel, const BlockAxes& gyro, std::size_t rows, double rateHz,
                    std::size_t block, const MotionOptions& o) {
    MotionReport r;
    r.durationS = static_cast<double>(rows) / rateHz;
    r.examined = !accel.axes.empty() || !gyro.axes.empty();
    r.sensors = !accel.axes.empty() && !gyro.axes.empty() ? "accelerometer and gyroscope"
                : !accel.axes.empty()                     ? "accelerometer"
                : !gyro.axes.empty()                      ? "gyroscope"
                                                          : "";
    const std::size_t blocks = rows / block + (rows % block != 0 ? 1 : 0);
    if (!r.examined || blocks < 8) {
        r.longestStill = {0.0, r.durationS};
        return r;
    }
    const double blockS = static_cast<double>(block) / rateHz;
    const auto window =
        std::max<std::size_t>(3, static_cast<std::size_t>(std::lround(o.windowS / blockS)));
    std::vector<double> score(blocks, 0.0);
    for (const BlockAxes* sensor : {&accel, &gyro}) {
        if (sensor->axes.empty()) {
            continue;
        }
        const std::vector<double> s = sensor == &accel ? accelScore(*sensor, window, o.leaveScore)
                                                       : gyroScore(*sensor, window, o.leaveScore);
        for (std::size_t j = 0; j < blocks && j < s.size(); ++j) {
            score[j] = std::max(score[j], s[j]);
        }
    }
    r.moving = segmentsOf(score, blockS, window, r.durationS, o);
    r.longestStill = longestStillOf(r.moving, r.durationS);
    return r;
}

std::size_t blockRows(double rateHz, const MotionOptions& o) {
    return std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(o.blockS * rateHz)));
}

std::string seconds(double s) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f", s);
    return text;
}

} // namespace

TimeSegment longestStillSegment(const std::vector<TimeSegment>& moving, double durationS) {
    return longestStillOf(moving, durationS);
}

double MotionReport::movingSeconds() const noexcept {
    double sum = 0.0;
    for (const TimeSegment& s : moving) {
        sum += s.seconds();
    }
    return sum;
}

std::string MotionReport::summary(std::size_t listed) const {
    if (moving.empty()) {
        return {};
    }
    char share[32];
    std::snprintf(share, sizeof share, "%.1f",
                  durationS > 0 ? 100.0 * movingSeconds() / durationS : 0.0);
    std::string text = "the sensor moves in " + std::to_string(moving.size()) +
                       (moving.size() == 1 ? " segment (" : " segments (") + share + " % of " +
                       seconds(durationS) + " s: ";
    for (std::size_t i = 0; i < moving.size() && i < listed; ++i) {
        text +=
            (i > 0 ? ", " : "") + seconds(moving[i].startS) + "-" + seconds(moving[i].endS) + " s";
    }
    if (moving.size() > listed) {
        text += ", ...";
    }
    return text + "); the longest still segment is " + seconds(longestStill.startS) + "-" +
           seconds(longestStill.endS) + " s";
}

MotionReport findMotion(const MotionSensor& accel, const MotionSensor& gyro, double rateHz,
                        const MotionOptions& options) {
    std::size_t rows = 0;
    for (const MotionSensor* s : {&accel, &gyro}) {
        for (const std::span<const double> axis : s->axes) {
            rows = rows == 0 ? axis.size() : std::min(rows, axis.size());
        }
    }
    const std::size_t block = blockRows(rateHz, options);
    MotionSensor a;
    MotionSensor g;
    for (const std::span<const double> axis : accel.axes) {
        a.axes.push_back(axis.first(rows));
    }
    for (const std::span<const double> axis : gyro.axes) {
        g.axes.push_back(axis.first(rows));
    }
    return detect(reduce(a, block), reduce(g, block), rows, rateHz, block, options);
}

MotionReport findMotion(const DataSet& data, const MotionOptions& options) {
    return findMotion(data, RowSpan{0, data.rows}, options);
}

MotionReport findMotion(const DataSet& data, RowSpan span, const MotionOptions& options) {
    span.end = std::min(span.end, data.rows);
    span.first = std::min(span.first, span.end);
    const std::size_t block = blockRows(data.sampleRateHz, options);
    BlockAxes accel;
    BlockAxes gyro;
    for (const Channel& c : data.channels) {
        BlockAxes* into = c.sensor == Sensor::Accelerometer ? &accel
                          : c.sensor == Sensor::Gyroscope   ? &gyro
                                                            : nullptr;
        if (into == nullptr || into->axes.size() == 3 || (!c.values && !c.store)) {
            continue;
        }
        into->axes.push_back(blockMeans(c, span.first, span.end, block));
        into->noise.push_back(blockNoise(into->axes.back()));
    }
    return detect(accel, gyro, span.end - span.first, data.sampleRateHz, block, options);
}

RowSpan rowsBetween(double fromS, double toS, double rateHz, std::size_t rows,
                    const std::string& fromOption, const std::string& toOption,
                    std::size_t minRows) {
    const double duration = static_cast<double>(rows) / rateHz;
    const std::string length = io::JsonWriter::number(duration);
    if (!std::isfinite(fromS) || fromS < 0.0 || fromS >= duration) {
        throw io::InputError(fromOption + " " + io::JsonWriter::number(fromS) +
                             " s is outside the recording (0 to " + length + " s)");
    }
    if (toS >= 0.0 && (!std::isfinite(toS) || toS > duration * (1.0 + 1e-12))) {
        throw io::InputError(toOption + " " + io::JsonWriter::number(toS) +
                             " s is outside the recording (0 to " + length + " s)");
    }
    if (toS >= 0.0 && toS <= fromS) {
        throw io::InputError(fromOption + " " + io::JsonWriter::number(fromS) +
                             " s must come before " + toOption + " " + io::JsonWriter::number(toS) +
                             " s");
    }
    RowSpan span = rowsOf({fromS, toS < 0.0 ? duration : toS}, rateHz, rows);
    if (span.end - span.first < minRows) {
        throw io::InputError(fromOption + " " + io::JsonWriter::number(fromS) + " " + toOption +
                             " " + io::JsonWriter::number(toS < 0.0 ? duration : toS) + ": " +
                             std::to_string(span.end - span.first) + " rows, too few to analyse (" +
                             std::to_string(minRows) + " at least)");
    }
    return span;
}

RowSpan rowsOf(const TimeSegment& segment, double rateHz, std::size_t rows) noexcept {
    const auto row = [&](double s) {
        const double r = std::nearbyint(std::max(0.0, s) * rateHz);
        return r >= static_cast<double>(rows) ? rows : static_cast<std::size_t>(r);
    };
    RowSpan span{row(segment.startS), row(segment.endS)};
    span.end = std::max(span.first, span.end);
    return span;
}

} // namespace imutester::analysis
