#pragma once

#include "analysis/DataSet.h"

#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QObject>

#include <memory>

namespace imutester::store {
class SampleStore;
}

namespace imutester::ui {

class AllanView;
class BenchViewController;
class TemperatureTrace;
class ThermalController;
class ThermalView;

// The temperature strip of the bench board shown (issue 26): what LiveThermal does for the
// window's own session, for the board the bench lends the views to. On the bench view's display
// ticks, at most once a second (the board sends a reading a second), the board's store's temp_c
// column goes to the strip, whose worker reduces it; a board without a temperature hides the
// strip, and so does the views' release (the next owner of the views shows its own).
// With the Thermal tab (setThermalTab), the tab analyses the board shown as LiveThermal does
// the window's own session: when the tab is chosen, and again when another board is shown
// while it is, the board's rows so far are copied on a worker (LiveThermal::snapshot) and
// handed to ThermalController; a board without a temperature gets the tab's empty state.
class BenchThermal : public QObject {
    Q_OBJECT
public:
    BenchThermal(BenchViewController& views, TemperatureTrace& trace, QObject* parent = nullptr);
    ~BenchThermal() override; // waits for the copy

    // The Thermal tab (view, a tab of allan's tables) and its controller follow the board shown.
    void setThermalTab(ThermalController& thermal, ThermalView& view, AllanView& allan);
    // Analyses the shown board's rows so far (what choosing the tab does); false when no board
    // is shown or the tab is not set.
    bool analyseShown();

    // The store whose temperature the strip shows (null: none), for tests.
    [[nodiscard]] const store::SampleStore* traced() const noexcept { return traced_; }
    // The store the tab analysed last (null: none, or a board without a temperature).
    [[nodiscard]] const store::SampleStore* analysed() const noexcept { return analysed_; }

signals:
    // A bench board's data set (or none, for a board without a temperature) went to the tab.
    void analysing();

private:
    void tick();
    void shownChanged();
    [[nodiscard]] bool tabChosen() const;

    BenchViewController& views_;
    TemperatureTrace& trace_;
    QElapsedTimer sinceTrace_;
    const store::SampleStore* traced_ = nullptr; // compared, never read through
    bool hidden_ = false; // the strip was hidden for a board without a temperature
    ThermalController* thermal_ = nullptr;
    ThermalView* view_ = nullptr;
    AllanView* allan_ = nullptr;
    const store::SampleStore* analysed_ = nullptr;   // compared, never read through
    const store::SampleStore* snapshotOf_ = nullptr; // the store the running copy reads
    QFutureWatcher<std::shared_ptr<const analysis::DataSet>> watcher_;
};

} // namespace imutester::ui
