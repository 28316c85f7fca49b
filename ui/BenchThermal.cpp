#include "BenchThermal.h"

#include "AllanView.h"
#include "BenchBoard.h"
#include "BenchViewController.h"
#include "BoardBench.h"
#include "LiveThermal.h"
#include "NoiseTermsTable.h"
#include "TemperatureTrace.h"
#include "ThermalController.h"
#include "ThermalView.h"

#include "acquisition/AcquisitionSession.h"
#include "store/SampleStore.h"

#include <QtConcurrent>

namespace imutester::ui {
namespace {

constexpr qint64 kTraceIntervalMs = 1000; // the board sends a temperature line a second
constexpr const char* kTemperatureColumn = "temp_c";

} // namespace

BenchThermal::BenchThermal(BenchViewController& views, TemperatureTrace& trace, QObject* parent)
    : QObject(parent)
    , views_(views)
    , trace_(trace) {
    connect(&views_, &BenchViewController::samplesDisplayed, this, &BenchThermal::tick);
    connect(&views_, &BenchViewController::shownChanged, this, &BenchThermal::shownChanged);
}

BenchThermal::~BenchThermal() {
    watcher_.waitForFinished();
}

void BenchThermal::setThermalTab(ThermalController& thermal, ThermalView& view, AllanView& allan) {
    thermal_ = &thermal;
    view_ = &view;
    allan_ = &allan;
    if (auto* tables = allan.findChild<NoiseTermsTable*>()) {
        connect(tables, &QTabWidget::currentChanged, this, [this] {
            if (tabChosen()) {
                (void)analyseShown();
            }
        });
    }
    connect(&watcher_, &QFutureWatcher<std::shared_ptr<const analysis::DataSet>>::finished, this,
            [this] {
                const BenchBoard* board = views_.shownBoard();
                // Only for the board still shown: a copy of another's is stale.
                if (board == nullptr || board->session() == nullptr ||
                    board->session()->history().get() != snapshotOf_) {
                    if (board != nullptr && tabChosen()) {
                        (void)analyseShown(); // the board shown since
                    }
                    return;
                }
                analysed_ = snapshotOf_;
                thermal_->show(watcher_.result());
                emit analysing();
            });
}

bool BenchThermal::tabChosen() const {
    const auto* tables = allan_ ? allan_->findChild<NoiseTermsTable*>() : nullptr;
    return tables != nullptr && tables->currentWidget() == view_;
}

bool BenchThermal::analyseShown() {
    const BenchBoard* board = views_.shownBoard();
    if (thermal_ == nullptr || board == nullptr || board->session() == nullptr) {
        return false;
    }
    std::shared_ptr<const store::SampleStore> store = board->session()->history();
    const auto banner = board->session()->board();
    const double rate = banner && banner->pollHz > 0.0 ? banner->pollHz : board->rateHz();
    if (!store || store->columnIndex(kTemperatureColumn) < 0 || !(rate > 0.0) ||
        store->rows() == 0) {
        // No temperature (or nothing yet): the tab's empty state, not another board's figures.
        analysed_ = nullptr;
        thermal_->show(nullptr);
        emit analysing();
        return true;
    }
    if (watcher_.isRunning()) {
        return true; // its result is dropped unless it is this board's
    }
    snapshotOf_ = store.get();
    const protocol::ScaleFactors scale = banner ? banner->scale : protocol::ScaleFactors{};
    const std::size_t rows = store->rows(); // what was recorded when the tab was chosen
    watcher_.setFuture(QtConcurrent::run(
        [store = std::move(store), rows, rate, scale, source = views_.shownSource().toStdString()] {
            return LiveThermal::snapshot(store, rows, rate, scale, source);
        }));
    return true;
}

void BenchThermal::shownChanged() {
    // Another board, or none: the strip shows nothing of the board before.
    traced_ = nullptr;
    hidden_ = false;
    sinceTrace_.invalidate();
    trace_.setTemperature({}, 0.0);
    // The tab in view follows the board shown.
    if (views_.shownBoard() != nullptr && tabChosen()) {
        (void)analyseShown();
    }
}

void BenchThermal::tick() {
    const BenchBoard* board = views_.shownBoard();
    if (board == nullptr || board->session() == nullptr) {
        return;
    }
    const std::shared_ptr<const store::SampleStore> store = board->session()->history();
    if (!store) {
        return;
    }
    const int column = store->columnIndex(kTemperatureColumn);
    if (column < 0) {
        if (!hidden_) {
            hidden_ = true;
            trace_.setTemperature({}, 0.0); // no temperature recorded: the strip stays hidden
        }
        return;
    }
    if (traced_ == store.get() && sinceTrace_.isValid() &&
        sinceTrace_.elapsed() < kTraceIntervalMs) {
        return;
    }
    // The banner's poll rate, else the device's timestamps' (as LiveThermal takes the session's).
    const auto banner = board->session()->board();
    const double rate = banner && banner->pollHz > 0.0 ? banner->pollHz : board->rateHz();
    if (!(rate > 0.0) || store->rows() == 0) {
        return;
    }
    traced_ = store.get();
    sinceTrace_.restart();
    trace_.setStoredTemperature(store, column, rate);
}

} // namespace imutester::ui
