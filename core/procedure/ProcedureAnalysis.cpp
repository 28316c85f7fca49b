#include "procedure/ProcedureAnalysis.h"

#include "allan/Confidence.h"
#include "allan/Deviation.h"
#include "io/InputError.h"
#include "oversampling/OversamplingAnalysis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <span>

namespace imutester::procedure {
namespace {

constexpr const char* kAxisLetters[3] = {"X", "Y", "Z"};

std::string hz(double rate) {
    char text[32];
    std::snprintf(text, sizeof text, "%g Hz", rate);
    return text;
}

std::string where(std::size_t row, double rate) {
    std::string text = "frequency ";
    text += std::to_string(row + 1);
    text += " (";
    text += hz(rate);
    text += ")";
    return text;
}

void checkSeries(const MagneticSeries& series, const std::string& what, std::size_t minimum) {
    const std::size_t n = series.size();
    for (std::size_t a = 0; a < 3; ++a) {
        if (series.axes[a].size() != n) {
            throw io::InputError(what + ": axis " + kAxisLetters[a] + " has " +
                                 std::to_string(series.axes[a].size()) + " samples, axis X " +
                                 std::to_string(n));
        }
        for (std::size_t i = 0; i < n; ++i) {
            if (!std::isfinite(series.axes[a][i])) {
                throw io::InputError(what + ": sample " + std::to_string(i + 1) + " of axis " +
                                     kAxisLetters[a] + " is not a finite number");
            }
        }
    }
    if (n < minimum) {
        throw io::InputError(what + ": " + std::to_string(n) + " samples, at least " +
                             std::to_string(minimum) + " needed");
    }
    if ((!series.times.empty() && series.times.size() != n) ||
        (!series.counter.empty() && series.counter.size() != n)) {
        throw io::InputError(what + ": times or counter do not have one entry per sample");
    }
}

double mean(std::span<const double> values) {
    double sum = 0.0;
    for (const double v : values) {
        sum += v;
    }
    return sum / static_cast<double>(values.size());
}

// Curve factors: every m up to 64 (the columns and the hump of a held series lie there), then
// octaves, all within Stable32's overlapping range.
std::vector<std::int64_t> curveFactors(std::size_t samples, std::int64_t largestColumn) {
    const std::int64_t limit =
        allan::largestGridFactor(allan::Statistic::Oadev, samples + 1, allan::GridRange::Stable32);
    std::vector<std::int64_t> m;
    for (std::int64_t k = 1; k <= std::min<std::int64_t>(64, limit); ++k) {
        m.push_back(k);
    }
    for (std::int64_t k = 128; k <= limit; k *= 2) {
        m.push_back(k);
    }
    for (std::int64_t k = 65; k <= std::min(largestColumn, limit); ++k) {
        if (!std::binary_search(m.begin(), m.end(), k)) {
            m.insert(std::upper_bound(m.begin(), m.end(), k), k);
        }
    }
    return m;
}

std::string formatNumber(double value, int digits = 3) {
    char text[48];
    std::snprintf(text, sizeof text, "%.*g", digits, value);
    return text;
}

} // namespace

std::vector<std::array<double, 3>> poseMeans(const std::vector<FrequencyRecordings>& recordings) {
    const std::size_t poses = recordings.empty() ? 0 : recordings.front().poses.size();
    std::vector<std::array<double, 3>> means(poses);
    for (std::size_t p = 0; p < poses; ++p) {
        std::array<double, 3> sum{};
        double count = 0.0;
        for (const FrequencyRecordings& r : recordings) {
            if (p >= r.poses.size()) {
                continue;
            }
            for (std::size_t a = 0; a < 3; ++a) {
                for (const double v : r.poses[p].axes[a]) {
                    sum[a] += v;
                }
            }
            count += static_cast<double>(r.poses[p].size());
        }
        for (std::size_t a = 0; a < 3; ++a) {
            means[p][a] = count > 0.0 ? sum[a] / count : 0.0;
        }
    }
    return means;
}

std::vector<std::int64_t> columnFactors(std::int64_t dm, std::size_t columns) {
    if (dm < 1) {
        throw io::InputError("dm must be a positive integer, got " + std::to_string(dm));
    }
    if (columns == 0) {
        throw io::InputError("at least one averaging factor column is needed");
    }
    std::vector<std::int64_t> m(columns);
    for (std::size_t k = 0; k < columns; ++k) {
        m[k] = 1 + static_cast<std::int64_t>(k) * dm;
    }
    return m;
}

double resultsCell(const std::vector<std::array<double, 3>>& poseMeans,
                   const std::array<double, 3>& deviations) {
    if (poseMeans.size() < 2) {
        throw io::InputError("the Results variance needs at least two poses, got " +
                             std::to_string(poseMeans.size()));
    }
    std::vector<double> lengths;
    lengths.reserve(poseMeans.size());
    for (const auto& b : poseMeans) {
        const double x = b[0] - deviations[0];
        const double y = b[1] - deviations[1];
        const double z = b[2] - deviations[2];
        lengths.push_back(std::sqrt(x * x + y * y + z * z));
    }
    const double mu = mean(lengths);
    double ss = 0.0;
    for (const double l : lengths) {
        ss += (l - mu) * (l - mu);
    }
    return ss / static_cast<double>(lengths.size() - 1);
}

SpreadSum averagedSpread(const std::vector<MagneticSeries>& poses, std::int64_t m,
                         const std::array<double, 3>& predictedVariance) {
    SpreadSum sum;
    const auto width = static_cast<std::size_t>(m);
    for (const MagneticSeries& pose : poses) {
        const std::size_t count = pose.size() / width;
        if (count < 2) {
            continue;
        }
        for (std::size_t a = 0; a < 3; ++a) {
            std::vector<double> averages(count);
            for (std::size_t k = 0; k < count; ++k) {
                averages[k] = mean(std::span<const double>(pose.axes[a]).subspan(k * width, width));
            }
            const double mu = mean(averages);
            double ss = 0.0;
            for (const double v : averages) {
                ss += (v - mu) * (v - mu);
            }
            sum.normalisedSquares += ss / predictedVariance[a];
            sum.dof += static_cast<double>(count - 1);
        }
    }
    return sum;
}

namespace {

// Inputs first, so that bad data fail before any work: every recording of every frequency,
// against result.factors and the first frequency's number of poses; result.frequenciesHz.
void checkRecordings(const std::vector<FrequencyRecordings>& recordings,
                     const AnalysisSettings& settings, ProcedureResult& result) {
    const std::size_t rows = recordings.size();
    const std::size_t poses = result.poses;
    for (std::size_t i = 0; i < rows; ++i) {
        const FrequencyRecordings& r = recordings[i];
        if (!(r.rateHz > 0.0) || !std::isfinite(r.rateHz)) {
            throw io::InputError("frequency " + std::to_string(i + 1) +
                                 ": the sample frequency must be positive");
        }
        const std::string at = where(i, r.rateHz);
        checkSeries(r.still, at + ", static recording", settings.minimumStaticPoints);
        const std::int64_t needed = 5 * result.factors.back() + 1;
        if (static_cast<std::int64_t>(r.still.size()) < needed) {
            throw io::InputError(
                at + ", static recording: " + std::to_string(r.still.size()) +
                " samples, the largest factor m = " + std::to_string(result.factors.back()) +
                " needs " + std::to_string(needed));
        }
        if (r.poses.size() != poses) {
            throw io::InputError(at + ": " + std::to_string(r.poses.size()) +
                                 " pose recordings, frequency 1 has " + std::to_string(poses));
        }
        for (std::size_t p = 0; p < poses; ++p) {
            checkSeries(r.poses[p], at + ", pose " + std::to_string(p + 1),
                        settings.minimumPosePoints);
        }
        result.frequenciesHz.push_back(r.rateHz);
    }
}

// Step 2: the matrices AllanDeviationsX, -Y, -Z (result.allan) and each frequency's static
// curve (result.curves); returns the oversampling analysis of each static recording.
std::vector<oversampling::OversamplingAnalysis>
allanMatrices(const std::vector<FrequencyRecordings>& recordings, const AnalysisSettings& settings,
              ProcedureResult& result) {
    const std::size_t rows = recordings.size();
    const std::size_t cols = result.factors.size() + 1; // + the curve's maximum
    for (auto& matrix : result.allan) {
        matrix.assign(rows, std::vector<AllanCell>(cols));
    }
    result.curves.resize(rows);
    std::vector<oversampling::OversamplingAnalysis> repeats(rows);
    for (std::size_t i = 0; i < rows; ++i) {
        const FrequencyRecordings& r = recordings[i];
        const double tau0 = 1.0 / r.rateHz;
        AllanCurve& curve = result.curves[i];
        allan::AveragingGrid grid;
        grid.kind = allan::AveragingGrid::Kind::List;
        grid.factors = curveFactors(r.still.size(), result.factors.back());
        allan::DeviationOptions options;
        options.statistic = allan::Statistic::Oadev;
        options.confidence = settings.allanConfidence;
        for (std::size_t a = 0; a < 3; ++a) {
            const allan::DeviationResult dev = allan::computeDeviation(
                r.still.axes[a], allan::DataKind::Rate, tau0, grid, options);
            if (a == 0) {
                for (const auto& point : dev.points) {
                    curve.m.push_back(point.m);
                    curve.tau.push_back(point.tau);
                }
            }
            std::size_t top = 0;
            for (std::size_t k = 0; k < dev.points.size(); ++k) {
                const auto& point = dev.points[k];
                if (!std::isfinite(point.dev)) {
                    throw io::InputError(where(i, r.rateHz) + ", axis " + kAxisLetters[a] +
                                         ": the Allan deviation at m = " + std::to_string(point.m) +
                                         " is not finite");
                }
                curve.dev[a].push_back(point.dev);
                curve.devLow[a].push_back(point.devLow);
                curve.devHigh[a].push_back(point.devHigh);
                if (point.dev > dev.points[top].dev) {
                    top = k;
                }
            }
            auto cellAt = [&](std::size_t k) {
                const auto& point = dev.points[k];
                return AllanCell{point.m, point.dev, point.devLow, point.devHigh, point.edf};
            };
            for (std::size_t j = 0; j + 1 < cols; ++j) {
                const auto it = std::find(curve.m.begin(), curve.m.end(), result.factors[j]);
                if (it == curve.m.end()) {
                    throw io::InputError(where(i, r.rateHz) +
                                         ": m = " + std::to_string(result.factors[j]) +
                                         " is beyond the static recording's Allan curve");
                }
                result.allan[a][i][j] = cellAt(static_cast<std::size_t>(it - curve.m.begin()));
            }
            result.allan[a][i][cols - 1] = cellAt(top);
        }
        const std::span<const double> channels[3] = {r.still.axes[0], r.still.axes[1],
                                                     r.still.axes[2]};
        oversampling::SampleClock clock;
        clock.pollingPeriod = tau0;
        clock.times = r.still.times;
        clock.counter = r.still.counter;
        repeats[i] = oversampling::analyseOversampling(channels, clock);
    }
    return repeats;
}

// Steps 6-7: Results (result.results) and the best cell (result.best); returns its value. A
// pose's mean field B_p is one physical field whatever the sample frequency, so it pools the
// pose's recordings at every frequency: every row then subtracts its Allan values from the same
// B_p, and rows differ only through the values under test (docs/procedure.md, "reading of
// step 6").
double resultsMatrix(const std::vector<FrequencyRecordings>& recordings, ProcedureResult& result) {
    const std::size_t rows = recordings.size();
    const std::size_t cols = result.factors.size() + 1; // + the curve's maximum
    const std::vector<std::array<double, 3>> means = poseMeans(recordings);
    result.results.assign(rows, std::vector<double>(cols));
    double bestValue = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < rows; ++i) {
        for (std::size_t j = 0; j < cols; ++j) {
            const std::array<double, 3> d = {result.allan[0][i][j].dev, result.allan[1][i][j].dev,
                                             result.allan[2][i][j].dev};
            const double value = resultsCell(means, d);
            result.results[i][j] = value;
            if (value < bestValue) {
                bestValue = value;
                result.best = {i, j};
            }
        }
    }
    return bestValue;
}

// The direct check (result.prediction): observed spread of m-averages over the Allan
// prediction.
void predictionCheck(const std::vector<FrequencyRecordings>& recordings,
                     const AnalysisSettings& settings, ProcedureResult& result) {
    const std::size_t rows = recordings.size();
    const std::size_t cols = result.factors.size() + 1; // + the curve's maximum
    result.prediction.assign(rows, std::vector<PredictionCell>(cols - 1));
    const double alpha = (1.0 - settings.predictionConfidence) / static_cast<double>(cols - 1);
    for (std::size_t i = 0; i < rows; ++i) {
        for (std::size_t j = 0; j + 1 < cols; ++j) {
            PredictionCell& cell = result.prediction[i][j];
            cell.m = result.factors[j];
            std::array<double, 3> variance{};
            double inverseEdf = 0.0;
            for (std::size_t a = 0; a < 3; ++a) {
                const AllanCell& c = result.allan[a][i][j];
                variance[a] = c.dev * c.dev;
                if (!(variance[a] > 0.0)) {
                    throw io::InputError(where(i, recordings[i].rateHz) + ", axis " +
                                         kAxisLetters[a] + ": zero Allan deviation at m = " +
                                         std::to_string(c.m) + " (a constant signal)");
                }
                inverseEdf += 1.0 / std::max(c.edf, 1.0);
            }
            const SpreadSum spread = averagedSpread(recordings[i].poses, cell.m, variance);
            if (spread.dof < 1.0) {
                throw io::InputError(where(i, recordings[i].rateHz) +
                                     ": the pose recordings are "
                                     "too short for two averages of m = " +
                                     std::to_string(cell.m) + " samples");
            }
            const double ratio2 = spread.normalisedSquares / spread.dof;
            // The log of a chi-square variance estimate has variance ~2/nu; the prediction's
            // own (mean over three axes) and the observed spread's add, which gives one
            // effective dof for the ratio (a Satterthwaite-style approximation).
            const double predictedDof = 9.0 / inverseEdf;
            cell.dof = 1.0 / (1.0 / spread.dof + 1.0 / predictedDof);
            cell.ratio = std::sqrt(ratio2);
            // SP 1065 eq. (45) applied to the ratio.
            cell.low =
                std::sqrt(ratio2 * cell.dof / allan::chiSquareQuantile(1.0 - alpha / 2, cell.dof));
            cell.high =
                std::sqrt(ratio2 * cell.dof / allan::chiSquareQuantile(alpha / 2, cell.dof));
            cell.within = cell.low <= 1.0 && 1.0 <= cell.high;
        }
    }
}

// Step 8 and the verdicts (result.verdicts), from the oversampling analyses and the Results.
void verdicts(const std::vector<oversampling::OversamplingAnalysis>& repeats, double bestValue,
              ProcedureResult& result) {
    const std::size_t rows = repeats.size();
    const std::size_t cols = result.factors.size() + 1; // + the curve's maximum
    double bestRowMinimum = bestValue;
    for (std::size_t i = 0; i < rows; ++i) {
        RowVerdict& v = result.verdicts.emplace_back();
        const auto& a = repeats[i];
        v.determined = a.determined;
        v.repeatsDetected = a.determined && a.oversampled;
        v.refreshRatio = a.refreshRatio;
        v.excess = a.excess;
        const auto& row = result.results[i];
        v.resultsMinimumColumn =
            static_cast<std::size_t>(std::min_element(row.begin(), row.end()) - row.begin());
        v.resultsMinimum = row[v.resultsMinimumColumn];
        v.predictionConsistent =
            std::all_of(result.prediction[i].begin(), result.prediction[i].end(),
                        [](const PredictionCell& c) { return c.within; });
        v.applicable = v.determined && !v.repeatsDetected;
        std::string reason;
        if (!v.determined) {
            reason = "no repeat verdict (";
            reason += a.note;
            reason += ")";
        } else if (v.repeatsDetected) {
            reason = "repeats detected: " + formatNumber(a.refreshRatio) + " polls per refresh (" +
                     formatNumber(a.excess, 2) + " standard errors above chance)";
        } else {
            reason = "no systematic repeats (refresh ratio " + formatNumber(a.refreshRatio) + ")";
        }
        reason += "; Results minimum " + formatNumber(v.resultsMinimum) + " at m = ";
        reason += v.resultsMinimumColumn + 1 == cols
                      ? "max"
                      : std::to_string(result.factors[v.resultsMinimumColumn]);
        // "The best cell" only for a row that is applicable: the wizard says there is no best
        // cell when none is (issue 23), so a row that is not is only the lowest.
        if (i != result.best.row) {
            reason += ", " + formatNumber(v.resultsMinimum / bestRowMinimum) + "x the lowest";
        } else {
            reason += v.applicable ? ", the best cell" : ", the lowest of the rows";
        }
        if (v.predictionConsistent) {
            reason += "; the plot predicts its own spread";
        } else {
            const auto worst = std::max_element(
                result.prediction[i].begin(), result.prediction[i].end(),
                [](const PredictionCell& x, const PredictionCell& y) {
                    return std::abs(std::log(x.ratio)) < std::abs(std::log(y.ratio));
                });
            reason += "; spread/prediction " + formatNumber(worst->ratio) +
                      " at m = " + std::to_string(worst->m) + " (interval " +
                      formatNumber(worst->low) + " to " + formatNumber(worst->high) + ")";
        }
        v.reason = reason;
    }
}

} // namespace

ProcedureResult analyseProcedure(const std::vector<FrequencyRecordings>& recordings,
                                 const AnalysisSettings& settings) {
    if (recordings.empty()) {
        throw io::InputError("the procedure needs at least one sample frequency");
    }
    if (!(settings.predictionConfidence > 0.0 && settings.predictionConfidence < 1.0) ||
        !(settings.allanConfidence > 0.0 && settings.allanConfidence < 1.0)) {
        throw io::InputError("confidence levels must lie strictly between 0 and 1");
    }
    ProcedureResult result;
    result.factors = columnFactors(settings.dm, settings.columns);
    const std::size_t poses = recordings.front().poses.size();
    result.poses = poses;
    if (poses < 2) {
        throw io::InputError("the procedure needs at least two poses, got " +
                             std::to_string(poses));
    }

    checkRecordings(recordings, settings, result);
    const std::vector<oversampling::OversamplingAnalysis> repeats =
        allanMatrices(recordings, settings, result);
    const double bestValue = resultsMatrix(recordings, result);
    predictionCheck(recordings, settings, result);
    verdicts(repeats, bestValue, result);
    return result;
}

} // namespace imutester::procedure
