#pragma once

#include "procedure/ProcedureDriver.h"

#include <QWizardPage>

class QLabel;
class QProgressBar;

namespace imutester::ui {

class ProcedureWizard;

// The procedure wizard's run page: what to do now (the prompt), where the run is in its plan,
// its progress, time and counters. The wizard drives the run; the page shows it and is
// complete once every recording is made and analysed.
class ProcedureRunPage : public QWizardPage {
    Q_OBJECT
public:
    explicit ProcedureRunPage(const ProcedureWizard* wizard);

    // The driver's status (s, of driver) after elapsedSeconds of the run.
    void showStatus(const procedure::DriverStatus& s, const procedure::ProcedureDriver& driver,
                    double elapsedSeconds);
    void setPrompt(const QString& text);
    // The run is recorded and analysed: the progress full, prompt the last word.
    void showDone(const QString& prompt);

    void initializePage() override { emit entered(); }
    // Back, or Cancel cleaning the visited pages up.
    void cleanupPage() override { emit left(); }
    [[nodiscard]] bool isComplete() const override;

signals:
    void entered();
    void left();

private:
    const ProcedureWizard* wizard_;
    QLabel* prompt_ = nullptr;
    QLabel* detail_ = nullptr;
    QLabel* stage_ = nullptr;
    QProgressBar* progress_ = nullptr;
};

} // namespace imutester::ui
