#pragma once

#include "logs/TimingQuality.h"

#include <QDialog>

class QCustomPlot;
class QFormLayout;
class QLabel;

namespace imutester::ui {

// How equidistant the samples on screen are (a log's timestamps, a recording's device clock, the
// live board's): rate, jitter, duplicated and out-of-order timestamps, gaps and bursts, what the
// app did about them, and a histogram of the intervals in units of the median interval.
class TimingPanel : public QDialog {
    Q_OBJECT
public:
    explicit TimingPanel(QWidget* parent = nullptr);

    // source: what the timestamps are ("device clock t_us of rec.csv").
    void setQuality(const QString& source, const logs::TimingQuality& quality);
    // The figures as shown, one "name: value" per line (tests, the clipboard).
    [[nodiscard]] QString summaryText() const;
    [[nodiscard]] QCustomPlot* histogram() const noexcept { return plot_; }

private:
    QLabel* verdict_ = nullptr;
    QFormLayout* figures_ = nullptr;
    QList<QLabel*> values_; // the figures' values, a label a row, updated in place
    QStringList rows_;
    QLabel* actions_ = nullptr;
    QCustomPlot* plot_ = nullptr;
};

// One line for a banner: "" when the timestamps are equidistant, else how far off they are and
// what the app does.
[[nodiscard]] QString timingSummary(const logs::TimingQuality& quality);
// The same without what the app does (the panel lists that under it).
[[nodiscard]] QString timingSummary(const logs::TimingQuality& quality, bool withActions);

} // namespace imutester::ui
