#pragma once

#include "analysis/AllanJob.h"
#include "analysis/AllanSettings.h"

#include "protocol/Sample.h"
#include "protocol/ScaleFactors.h"
#include "store/SampleStore.h"
#include "streaming/RunningDeviation.h"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace imutester::analysis {

// One refresh of the live analysis, frozen on the GUI thread.
struct LiveAnalysisRequest {
    std::uint64_t generation = 0;
    AllanSettings settings;            // tau0 = the board's polling period
    std::vector<std::string> channels; // axes to analyse ("gx", ...)
    bool physicalUnits = true;
    protocol::ScaleFactors scale;
    // The session's history and how much of it to take: rows [0, rows).
    std::shared_ptr<const store::SampleStore> store;
    std::size_t rows = 0;
};

// The Allan curves, noise terms and oversampling verdicts of a running acquisition, read from
// the session's store (the history on disk): one streaming::RunningDeviation per analysed axis,
// so a refresh costs the new samples only and memory does not grow with the history; the
// engines are rebuilt from the store when the statistic, grid or channels change. The noise fit
// is made from the running overlapping Allan variances (noise::fitNoiseModel on variances, with
// the covariance model), never from the samples. The repeat statistics look at the most recent
// samples (a bounded window). Used by one background job at a time (the caller serialises the
// jobs); owns no Qt object.
class LiveAnalysis {
public:
    // Samples in the window of the repeat statistics.
    static constexpr std::size_t kRepeatWindow = 20000;

    [[nodiscard]] AllanJobResult run(const LiveAnalysisRequest& request);
    [[nodiscard]] std::size_t samples() const noexcept { return rows_; }
    // Bytes the engines hold (does not grow with the history).
    [[nodiscard]] std::size_t memoryBytes() const noexcept;

private:
    struct Engine {
        std::string channel;
        int column = -1;
        std::unique_ptr<streaming::RunningDeviation> deviation;
        // OADEV at octaves for the noise fit, when the view shows another statistic or grid.
        std::unique_ptr<streaming::RunningDeviation> fitVariances;
    };

    void updateEngines(const LiveAnalysisRequest& request);
    [[nodiscard]] static AllanChannelResult
    channelResult(Engine& e, const LiveAnalysisRequest& request, std::size_t total);

    std::vector<Engine> engines_;
    AllanSettings engineSettings_;
    const store::SampleStore* engineStore_ = nullptr;
    bool haveEngines_ = false;
    std::size_t rows_ = 0;
};

} // namespace imutester::analysis
