#pragma once

#include "procedure/ProcedureAnalysis.h"
#include "procedure/ProcedureDriver.h"

#include <QWizardPage>

class QCheckBox;
class QDoubleSpinBox;
class QHBoxLayout;
class QLabel;
class QLineEdit;
class QSpinBox;

namespace imutester::ui {

// The procedure wizard's setup page: everything the run needs (port, f1, steps, poses, dm,
// points, report folder), what the run will take, and its error, checked before Next.
class ProcedureSetupPage : public QWizardPage {
    Q_OBJECT
public:
    // developerMode allows static recordings shorter than the paper's 16000 points;
    // simulatedSpeed is the in-process simulated board's speed (the estimate counts it).
    ProcedureSetupPage(bool developerMode, double simulatedSpeed, QWidget* parent = nullptr);

    [[nodiscard]] procedure::DriverSettings driverSettings() const;
    [[nodiscard]] procedure::AnalysisSettings analysisSettings() const;
    void setRun(const QString& port, double f1Hz, int steps, int poses, int staticPoints,
                int posePoints, const QString& reportFolder);
    // The error of the current settings, or empty.
    [[nodiscard]] QString setupError() const;
    // The wall seconds the run is planned to take (the simulated board's speed included).
    [[nodiscard]] double estimatedSeconds() const;
    [[nodiscard]] QString port() const;
    [[nodiscard]] bool simulatedPort() const;
    [[nodiscard]] QString reportFolder() const;

    [[nodiscard]] bool isComplete() const override { return setupError().isEmpty(); }
    bool validatePage() override;

private:
    [[nodiscard]] QHBoxLayout* portRow();
    [[nodiscard]] QHBoxLayout* folderRow();
    void updateEstimate();

    bool developerMode_ = false;
    double simulatedSpeed_ = 1.0;
    QLineEdit* port_ = nullptr;
    QDoubleSpinBox* f1_ = nullptr;
    QSpinBox* steps_ = nullptr;
    QSpinBox* poses_ = nullptr;
    QSpinBox* dm_ = nullptr;
    QSpinBox* columns_ = nullptr;
    QSpinBox* staticPoints_ = nullptr;
    QSpinBox* posePoints_ = nullptr;
    QCheckBox* commandable_ = nullptr;
    QLineEdit* folder_ = nullptr;
    QLabel* estimate_ = nullptr;
    QLabel* error_ = nullptr;
};

} // namespace imutester::ui
