#pragma once

#include "procedure/ProcedureAnalysis.h"
#include "procedure/ProcedureDriver.h"
#include "sim/Board.h"

#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QWizard>

#include <memory>
#include <optional>

class QCustomPlot;
class QTableWidget;
class QTimer;

namespace imutester::acquisition {
class AcquisitionSession;
}

namespace imutester::ui {

class ProcedureResultsPage;
class ProcedureRunPage;
class ProcedureSetupPage;

// How the wizard may be run beyond what its first page asks.
struct ProcedureWizardOptions {
    // Developer mode: static recordings shorter than the paper's 16000 points (tests, demos).
    bool developerMode = false;
    double simulatedSpeed = 1.0;     // the in-process simulated board's speed
    sim::BoardConfig simulatedBoard; // its configuration at power-up
};

// The seed paper's applicability procedure, guided (docs/procedure.md): a setup page (port,
// f1, steps, poses, dm, points, report folder: ProcedureSetupPage), a run page (progress, time
// left, poses counted, prompts for a board that takes no commands: ProcedureRunPage) and a
// results page (Results table and heat map, the verdict of each sample frequency, the best cell,
// the prediction check, Save Report: ProcedureResultsPage). The wizard runs the procedure: it
// drives the board through procedure::ProcedureDriver from a QTimer, analyses the recordings on
// a worker thread (QtConcurrent), never on the GUI thread, and writes the report.
class ProcedureWizard : public QWizard {
    Q_OBJECT
public:
    enum PageId { SetupPageId, RunPageId, ResultsPageId };

    explicit ProcedureWizard(QWidget* parent = nullptr, ProcedureWizardOptions options = {});
    ~ProcedureWizard() override;

    // The settings the setup page holds now, and setting them (tests, scripting).
    [[nodiscard]] procedure::DriverSettings driverSettings() const;
    [[nodiscard]] procedure::AnalysisSettings analysisSettings() const;
    void setRun(const QString& port, double f1Hz, int steps, int poses, int staticPoints,
                int posePoints, const QString& reportFolder);
    // The setup page's error for the current settings, or empty.
    [[nodiscard]] QString setupError() const;
    // The wall seconds the run is planned to take (the simulated board's speed included), as the
    // setup page shows it.
    [[nodiscard]] double estimatedSeconds() const;

    [[nodiscard]] const procedure::ProcedureDriver* driver() const noexcept {
        return driver_.get();
    }
    [[nodiscard]] const procedure::ProcedureResult* result() const noexcept {
        return result_ ? &*result_ : nullptr;
    }
    [[nodiscard]] QTableWidget* resultsTable() const noexcept;
    [[nodiscard]] QCustomPlot* heatMap() const noexcept;

    // Writes the report folder: the matrices (CSV), report.json, the Allan plots and the heat
    // map (PNG) and a one-page report.pdf next to the recordings. Returns the error, or empty.
    QString saveReport();

    void done(int result) override;

signals:
    void runFinished(bool ok); // recordings analysed (true) or the run failed (false)
    void reportSaved(const QString& folder);

private:
    void startRun();
    void stopRun();
    // The run page was left: Back discards the run (a half-finished run is no result); Cancel
    // (closing) stops it and keeps what it recorded.
    void leaveRun();
    void tick();
    void analysed();
    void fillResults();
    // Back from the run page: removes the folder (or the files) the run created.
    void discardRun();

    ProcedureWizardOptions options_;
    ProcedureSetupPage* setup_ = nullptr;
    ProcedureRunPage* run_ = nullptr;
    ProcedureResultsPage* results_ = nullptr;
    QElapsedTimer runClock_;
    QString runFolder_;
    bool createdRunFolder_ = false;
    bool closing_ = false; // done() is cleaning the pages up: not a Back

    std::unique_ptr<acquisition::AcquisitionSession> session_;
    std::unique_ptr<procedure::ProcedureDriver> driver_;
    QTimer* timer_ = nullptr;
    struct Outcome {
        std::optional<procedure::ProcedureResult> result;
        QString error;
    };
    QFutureWatcher<Outcome> watcher_;
    std::optional<procedure::ProcedureResult> result_;
    bool analysing_ = false;
};

} // namespace imutester::ui
