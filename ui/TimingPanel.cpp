#include "TimingPanel.h"

#include <QDialogButtonBox>
#include <QFormLayout>
#include <QLabel>
#include <QVBoxLayout>

#include <qcustomplot.h>

#include <algorithm>

namespace imutester::ui {
namespace {

QString seconds(double s) {
    const double a = std::abs(s);
    if (a == 0.0) {
        return QStringLiteral("0 s");
    }
    if (a < 1e-9) {
        return QObject::tr("under 1 ns"); // the rounding of timestamps in seconds
    }
    if (a < 1e-3) {
        return QString::number(s * 1e6, 'g', 4) + QStringLiteral(" \u00b5s");
    }
    if (a < 1.0) {
        return QString::number(s * 1e3, 'g', 4) + QStringLiteral(" ms");
    }
    return QString::number(s, 'g', 6) + QStringLiteral(" s");
}

QString count(std::size_t n, const char* one, const char* many) {
    return QString::number(static_cast<qulonglong>(n)) + QLatin1Char(' ') +
           QString::fromLatin1(n == 1 ? one : many);
}

} // namespace

QString timingSummary(const logs::TimingQuality& q) {
    return timingSummary(q, true);
}

QString timingSummary(const logs::TimingQuality& q, bool withActions) {
    if (q.samples < 2 || q.equidistant()) {
        return {};
    }
    QStringList problems;
    if (q.gaps > 0) {
        problems << QObject::tr("%1 (longest %2, about %3 samples missing)")
                        .arg(count(q.gaps, "gap", "gaps"), seconds(q.longestGapS))
                        .arg(QString::number(q.missingSamples, 'f', 0));
    }
    if (q.duplicates > 0) {
        problems << count(q.duplicates, "duplicated timestamp", "duplicated timestamps");
    }
    if (q.outOfOrder > 0) {
        problems << QObject::tr("%1 out of order").arg(count(q.outOfOrder, "sample", "samples"));
    }
    if (q.medianIntervalS > 0.0 && q.jitterMatters()) {
        problems << QObject::tr("jitter %1 RMS (%2 % of the interval), which changes the first "
                                "Allan points by %3 %")
                        .arg(seconds(q.jitterRmsS))
                        .arg(QString::number(100.0 * q.jitterRmsS / q.medianIntervalS, 'g', 3))
                        .arg(QString::number(100.0 * q.jitterAllanChange, 'g', 2));
    }
    QString text = QObject::tr("The samples are not equidistant: %1.")
                       .arg(problems.join(QStringLiteral(", ")));
    if (withActions) {
        // What the app does, in short (the panel lists the core's full sentences).
        QStringList done;
        if (q.outOfOrder > 0) {
            done << QObject::tr("sorted by timestamp");
        }
        if (q.duplicates > 0) {
            done << QObject::tr("the later sample of each duplicate dropped");
        }
        if (q.gaps > 0) {
            done << QObject::tr("gaps marked, not filled (the analysis treats the samples around "
                                "them as consecutive)");
        }
        if (q.medianIntervalS > 0.0 && q.jitterMatters()) {
            done << QObject::tr("tau0 taken as the median interval");
        }
        if (!done.isEmpty()) {
            text += QObject::tr(" Done: %1.").arg(done.join(QStringLiteral("; ")));
        }
    }
    return text;
}

TimingPanel::TimingPanel(QWidget* parent)
    : QDialog(parent) {
    setWindowTitle(tr("Timing quality"));
    auto* layout = new QVBoxLayout(this);
    verdict_ = new QLabel(this);
    verdict_->setWordWrap(true);
    verdict_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(verdict_);
    auto* figures = new QWidget(this);
    figures->setObjectName(QStringLiteral("timingFigures"));
    figures->setAccessibleName(tr("Timing figures"));
    figures_ = new QFormLayout(figures);
    figures_->setContentsMargins(0, 4, 0, 4);
    layout->addWidget(figures);
    actions_ = new QLabel(this);
    actions_->setWordWrap(true);
    layout->addWidget(actions_);
    plot_ = new QCustomPlot(this);
    plot_->setObjectName(QStringLiteral("intervalHistogram"));
    plot_->setMinimumHeight(200);
    plot_->xAxis->setLabel(tr("interval / median interval (the last bar: 3 and longer)"));
    plot_->yAxis->setLabel(tr("intervals"));
    plot_->setAccessibleName(tr("Histogram of the intervals between samples"));
    layout->addWidget(plot_, 3);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, this);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::close);
    layout->addWidget(buttons);
    resize(560, 640);
}

void TimingPanel::setQuality(const QString& source, const logs::TimingQuality& q) {
    const QString summary = timingSummary(q, false);
    verdict_->setText(tr("<b>%1</b><br>%2")
                          .arg(source.toHtmlEscaped(),
                               summary.isEmpty()
                                   ? tr("Equidistant: no gap, duplicate or out-of-order sample, "
                                        "and no jitter that changes the Allan plot by 1 %.")
                                   : summary.toHtmlEscaped()));
    const QList<QPair<QString, QString>> rows = {
        {tr("Samples"), QString::number(static_cast<qulonglong>(q.samples))},
        {tr("Rate (from the median interval)"), QString::number(q.rateHz, 'g', 8) + tr(" Hz")},
        {tr("Median interval"), seconds(q.medianIntervalS)},
        {tr("Mean interval"), seconds(q.meanIntervalS)},
        {tr("Jitter (RMS)"), seconds(q.jitterRmsS)},
        {tr("Jitter (largest)"), seconds(q.jitterMaxS)},
        {tr("Jitter's effect on the first Allan points"),
         // Rounding leftovers (4e-13 %) say nothing: under 0.001 % is none that shows.
         100.0 * q.jitterAllanChange < 0.001
             ? tr("under 0.001 %")
             : QString::number(100.0 * q.jitterAllanChange, 'g', 2) + QStringLiteral(" %")},
        {tr("Out of order"), QString::number(static_cast<qulonglong>(q.outOfOrder))},
        {tr("Duplicated timestamps"), QString::number(static_cast<qulonglong>(q.duplicates))},
        {tr("Gaps (over 1.5 intervals)"), QString::number(static_cast<qulonglong>(q.gaps))},
        {tr("Longest gap"), seconds(q.longestGapS)},
        {tr("Samples missing in gaps"), QString::number(q.missingSamples, 'f', 0)},
        {tr("Bursts (under 0.5 interval)"), QString::number(static_cast<qulonglong>(q.bursts))},
    };
    // The same rows every time: their labels are made once and updated in place, so a screen
    // reader holding them is never left with deleted ones (issue 23 item 1).
    rows_.clear();
    for (qsizetype i = 0; i < rows.size(); ++i) {
        const auto& [name, value] = rows[i];
        if (i == values_.size()) {
            auto* label = new QLabel;
            label->setTextInteractionFlags(Qt::TextSelectableByMouse);
            figures_->addRow(name + QLatin1Char(':'), label);
            values_ << label;
        }
        values_[i]->setText(value);
        rows_ << name + QStringLiteral(": ") + value;
    }
    QStringList done;
    for (const std::string& a : q.actions) {
        done << QStringLiteral("\u2022 ") + QString::fromStdString(a).toHtmlEscaped();
    }
    actions_->setText(done.isEmpty()
                          ? tr("Nothing to repair.")
                          : tr("What the app does:<br>") + done.join(QStringLiteral("<br>")));

    plot_->clearPlottables();
    auto* bars = new QCPBars(plot_->xAxis, plot_->yAxis);
    QVector<double> keys;
    QVector<double> values;
    double top = 1.0;
    for (std::size_t i = 0; i < q.histogram.size() && i < q.histogramCentres.size(); ++i) {
        if (q.histogram[i] == 0) {
            continue; // no bar: a log axis has no 0
        }
        keys << q.histogramCentres[i];
        values << static_cast<double>(q.histogram[i]);
        top = std::max(top, static_cast<double>(q.histogram[i]));
    }
    bars->setData(keys, values, true);
    bars->setWidth(0.09);
    bars->setBaseValue(0.5);
    bars->setPen(Qt::NoPen);
    bars->setBrush(QColor(31, 119, 180));
    // A log scale: one bin holds nearly every interval of a clean series, and the few others
    // (gaps, bursts) are what the panel is for.
    plot_->yAxis->setScaleType(QCPAxis::stLogarithmic);
    plot_->yAxis->setTicker(QSharedPointer<QCPAxisTickerLog>::create());
    plot_->yAxis->setRange(0.5, top * 2.0);
    plot_->xAxis->setRange(-0.1, 3.1);
    plot_->replot();
}

QString TimingPanel::summaryText() const {
    return rows_.join(QLatin1Char('\n'));
}

} // namespace imutester::ui
