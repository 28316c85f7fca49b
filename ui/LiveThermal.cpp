#include "LiveThermal.h"

#include "AllanView.h"
#include "LiveSessionController.h"
#include "NoiseTermsTable.h"
#include "TemperatureTrace.h"
#include "ThermalController.h"
#include "ThermalView.h"

#include "analysis/AllanJob.h"
#include "analysis/SourceHeader.h"
#include "protocol/Sample.h"

#include <QtConcurrent>

namespace imutester::ui {
namespace {

constexpr qint64 kTraceIntervalMs = 1000; // the board sends a temperature line a second
constexpr const char* kTemperatureColumn = "temp_c";

} // namespace

LiveThermal::LiveThermal(LiveSessionController& live, ThermalController& thermal,
                         TemperatureTrace& trace, ThermalView& view, AllanView& allan)
    : QObject(nullptr)
    , live_(live)
    , thermal_(thermal)
    , trace_(trace)
    , view_(view) {
    connect(&live_, &LiveSessionController::samplesDisplayed, this, &LiveThermal::tick);
    connect(&live_, &LiveSessionController::replacingData, this, [this] {
        traced_ = nullptr; // a new session: its strip at its first tick
        sinceTrace_.invalidate();
    });
    // The Thermal tab chosen: the analysis of what was recorded so far, once.
    if (auto* tables = allan.findChild<NoiseTermsTable*>()) {
        connect(tables, &QTabWidget::currentChanged, this, [this, tables](int index) {
            if (tables->widget(index) == &view_) {
                (void)analyseSoFar();
            }
        });
    }
    connect(&watcher_, &QFutureWatcher<std::shared_ptr<const analysis::DataSet>>::finished, this,
            [this] {
                std::shared_ptr<const analysis::DataSet> data = watcher_.result();
                // A session that ended and gave the window to a file keeps the file's analysis.
                // Views lent to a bench board: its tab is BenchThermal's.
                if (data && live_.acquiring() && !live_.viewsLent()) {
                    thermal_.show(std::move(data));
                    emit analysing();
                }
            });
}

LiveThermal::~LiveThermal() {
    watcher_.waitForFinished();
}

double LiveThermal::rateHz() const {
    const acquisition::AcquisitionSession* session = live_.session();
    if (session == nullptr) {
        return 0.0;
    }
    if (const auto board = session->board(); board && board->pollHz > 0.0) {
        return board->pollHz;
    }
    return session->counters().decoder.rateHz();
}

void LiveThermal::tick() {
    const acquisition::AcquisitionSession* session = live_.session();
    if (session == nullptr) {
        return;
    }
    const std::shared_ptr<const store::SampleStore> store = session->history();
    if (!store || store->columnIndex(kTemperatureColumn) < 0) {
        return; // no temperature recorded: the strip stays hidden
    }
    if (traced_ == store.get() && sinceTrace_.isValid() &&
        sinceTrace_.elapsed() < kTraceIntervalMs) {
        return;
    }
    const double rate = rateHz();
    if (!(rate > 0.0) || store->rows() == 0) {
        return;
    }
    traced_ = store.get();
    sinceTrace_.restart();
    trace_.setStoredTemperature(store, store->columnIndex(kTemperatureColumn), rate);
}

bool LiveThermal::analyseSoFar() {
    const acquisition::AcquisitionSession* session = live_.session();
    if (session == nullptr || !live_.acquiring() || live_.viewsLent()) {
        return false; // lent: the tab analyses the bench board shown (BenchThermal)
    }
    std::shared_ptr<const store::SampleStore> store = session->history();
    const double rate = rateHz();
    if (!store || store->columnIndex(kTemperatureColumn) < 0 || !(rate > 0.0) ||
        store->rows() == 0) {
        return false;
    }
    if (watcher_.isRunning()) {
        return true; // the copy under way is of nearly the same rows
    }
    const protocol::ScaleFactors scale =
        session->board() ? session->board()->scale : protocol::ScaleFactors{};
    const std::size_t rows = store->rows(); // what was recorded when the tab was chosen
    watcher_.setFuture(QtConcurrent::run([store = std::move(store), rows, rate, scale,
                                          source = live_.recordingPath().toStdString()] {
        return snapshot(store, rows, rate, scale, source);
    }));
    return true;
}

std::shared_ptr<const analysis::DataSet>
LiveThermal::snapshot(const std::shared_ptr<const store::SampleStore>& store, std::size_t rows,
                      double rateHz, const protocol::ScaleFactors& scale,
                      const std::string& source) {
    const int temperatureColumn = store ? store->columnIndex(kTemperatureColumn) : -1;
    if (temperatureColumn < 0 || rows == 0) {
        return nullptr;
    }
    auto data = std::make_shared<analysis::DataSet>();
    data->source = source;
    data->sampleRateHz = rateHz;
    data->rateOrigin = "the live session";
    data->isRecording = true;
    data->rows = rows;
    // Copies of rows [0, rows): the store grows while the analysis reads, and every column
    // must end at the same row.
    const auto copy = [&](int column, double factor) {
        analysis::AllanChannelInput input;
        input.store = store;
        input.column = column;
        input.scale = factor;
        return analysis::channelSamples(input, rows);
    };
    for (const std::string_view axis : protocol::kAxisNames) {
        const std::string name(axis);
        const int column = store->columnIndex(name);
        if (column < 0) {
            continue;
        }
        analysis::Channel c;
        c.name = name;
        c.sensor = analysis::sensorOf(name);
        c.unit = analysis::physicalUnit(c.sensor);
        c.values = copy(column, analysis::countScale(c.sensor, scale));
        c.unitOrigin = "the board";
        c.scaleOrigin = "the banner";
        data->channels.push_back(std::move(c));
    }
    data->temperature.name = kTemperatureColumn;
    data->temperature.unit = "degC";
    data->temperature.values = copy(temperatureColumn, 1.0);
    return data;
}

} // namespace imutester::ui
