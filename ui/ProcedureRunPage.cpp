#include "ProcedureRunPage.h"

#include "ProcedureText.h"
#include "ProcedureWizard.h"

#include <QLabel>
#include <QProgressBar>
#include <QVBoxLayout>

#include <cmath>

namespace imutester::ui {

ProcedureRunPage::ProcedureRunPage(const ProcedureWizard* wizard)
    : wizard_(wizard) {
    setTitle(tr("Rotation test: recording"));
    auto* layout = new QVBoxLayout(this);
    prompt_ = new QLabel;
    prompt_->setObjectName(QStringLiteral("prompt"));
    prompt_->setWordWrap(true);
    QFont big = prompt_->font();
    big.setPointSizeF(big.pointSizeF() * 1.3);
    prompt_->setFont(big);
    progress_ = new QProgressBar;
    progress_->setRange(0, 1000);
    progress_->setAccessibleName(tr("Procedure progress"));
    detail_ = new QLabel;
    detail_->setObjectName(QStringLiteral("detail"));
    detail_->setWordWrap(true);
    // Where the run is in its plan, in words (a progress bar alone says nothing of what comes).
    stage_ = new QLabel;
    stage_->setObjectName(QStringLiteral("stage"));
    stage_->setWordWrap(true);
    layout->addWidget(prompt_);
    layout->addWidget(stage_);
    layout->addWidget(progress_);
    layout->addWidget(detail_);
    layout->addStretch();
}

bool ProcedureRunPage::isComplete() const {
    return wizard_->result() != nullptr;
}

void ProcedureRunPage::setPrompt(const QString& text) {
    prompt_->setText(text);
}

void ProcedureRunPage::showDone(const QString& prompt) {
    progress_->setValue(1000);
    prompt_->setText(prompt);
}

void ProcedureRunPage::showStatus(const procedure::DriverStatus& s,
                                  const procedure::ProcedureDriver& driver, double elapsedSeconds) {
    progress_->setValue(static_cast<int>(std::lround(s.progress * 1000.0)));
    prompt_->setText(
        QString::fromStdString(s.step == procedure::DriverStep::Failed ? s.error : s.prompt));
    QString detail = tr("Poses done: %1 of %2").arg(s.posesDone).arg(driver.settings().poses);
    if (s.pointsNeeded > 0) {
        detail += tr(" — points %1 of %2").arg(s.points).arg(s.pointsNeeded);
    }
    detail += tr(" — measured rate %1 Hz").arg(s.measuredRateHz, 0, 'f', 2);
    detail +=
        tr(" — %1 elapsed, about %2 left").arg(clockText(elapsedSeconds), clockText(s.secondsLeft));
    if (s.restarts > 0) {
        detail += tr(" — %1 recordings restarted").arg(s.restarts);
    }
    detail_->setText(detail);
    const procedure::DriverSettings& plan = driver.settings();
    const QString frequency = tr("f%1 = %2 (%3 of %4)")
                                  .arg(s.frequency + 1)
                                  .arg(hzLabel(driver.frequencyHz(s.frequency)))
                                  .arg(s.frequency + 1)
                                  .arg(plan.steps);
    const QString step = QString::fromLatin1(procedure::driverStepName(s.step));
    stage_->setText(s.posing ? tr("Poses: %1, pose %2 of %3 at %4")
                                   .arg(step)
                                   .arg(s.pose + 1)
                                   .arg(plan.poses)
                                   .arg(frequency)
                             : tr("Static recordings: %1 at %2").arg(step, frequency));
}

} // namespace imutester::ui
