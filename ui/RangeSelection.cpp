#include "RangeSelection.h"

#include "AllanView.h"
#include "Banner.h"
#include "TimeSeriesBuffer.h"
#include "TimeSeriesView.h"

#include <QFileInfo>
#include <QMouseEvent>
#include <QSettings>
#include <QUrl>
#include <QtConcurrent>
#include <qcustomplot.h>

#include <algorithm>
#include <cmath>

namespace imutester::ui {
namespace {

constexpr auto kRangeGroup = "analysisRange/";
// Fewer rows than this make no Allan point worth showing.
constexpr std::size_t kMinRows = 16;

QString seconds(double s) {
    return QString::number(s, 'f', 2);
}

} // namespace

RangeSelection::RangeSelection(TimeSeriesView& series, const TimeSeriesBuffer& buffer,
                               AllanView& allan, QWidget* bannerParent)
    : QObject(bannerParent)
    , series_(series)
    , buffer_(buffer)
    , allan_(allan) {
    motionBanner_ = new Banner(Banner::Kind::Warning, bannerParent);
    motionBanner_->setObjectName(QStringLiteral("motionBanner"));
    motionBanner_->addAction(tr("Analyse Longest Still Segment"),
                             [this](bool) { analyseLongestStill(); });
    motionBanner_->setDetails(
        tr("Why: the Allan deviation assumes a still sensor. A turn, a hand or a flight adds the "
           "motion's own variation to the noise: the curve bends up at the taus of the motion and "
           "the noise terms fitted to it are wrong. Segments where the accelerometer's magnitude "
           "leaves its still value, its direction turns, or the gyroscope reads more than its "
           "noise explains are shaded orange on the time series; analyse a still segment, or "
           "Shift+drag a range of your own."));
    motionBanner_->addAction(
        tr("Why?"), [this](bool on) { motionBanner_->setDetailsVisible(on); }, true);
    motionBanner_->setClosable(true);
    motionBanner_->hide();
    rangeBanner_ = new Banner(Banner::Kind::Info, bannerParent);
    rangeBanner_->setObjectName(QStringLiteral("rangeBanner"));
    rangeBanner_->addAction(tr("Whole Recording"), [this](bool) { resetRange(); });
    rangeBanner_->hide();
    connect(&watcher_, &QFutureWatcher<analysis::MotionReport>::finished, this,
            &RangeSelection::motionDone);
    series_.plot()->installEventFilter(this);
}

RangeSelection::~RangeSelection() {
    // The search holds its own reference to the data; wait so it does not outlive the watcher.
    watcher_.waitForFinished();
}

QString RangeSelection::settingsKey() const {
    const QString path = QFileInfo(QString::fromStdString(data_->source)).absoluteFilePath();
    return kRangeGroup + QString::fromLatin1(QUrl::toPercentEncoding(path));
}

void RangeSelection::showDataSet(std::shared_ptr<const analysis::DataSet> data) {
    data_ = std::move(data);
    range_.reset();
    committed_.reset();
    motion_.reset();
    shades_ = TimeShading{}; // the time series' rebuild deleted its items
    motionBanner_->hide();
    rangeBanner_->hide();
    allan_.setRowRange(0, 0);
    if (!data_ || data_->rows == 0) {
        return;
    }
    const QStringList kept = QSettings().value(settingsKey()).toStringList();
    if (kept.size() == 2) {
        setRange(kept[0].toDouble(), kept[1].toDouble());
    }
    searching_ = ++generation_;
    // The watcher follows only the newest search; the data set is the worker's own reference.
    watcher_.setFuture(QtConcurrent::run([data = data_] { return analysis::findMotion(*data); }));
}

void RangeSelection::clear() {
    ++generation_;
    data_.reset();
    range_.reset();
    committed_.reset();
    motion_.reset();
    shades_ = TimeShading{};
    motionBanner_->hide();
    rangeBanner_->hide();
    allan_.setRowRange(0, 0);
}

void RangeSelection::motionDone() {
    if (searching_ != generation_ || !data_) {
        return; // another file came meanwhile
    }
    motion_ = watcher_.result();
    if (motion_->moves()) {
        QString text = QString::fromStdString(motion_->summary());
        text[0] = text[0].toUpper();
        motionBanner_->setText(text + tr(". The Allan deviation assumes a still sensor: motion "
                                         "bends its curve (moving segments shaded orange)."));
        motionBanner_->show();
    }
    draw();
    emit motionFound();
}

double RangeSelection::timeAt(double s) const {
    const std::size_t rows = buffer_.size();
    if (rows == 0 || !data_) {
        return s;
    }
    const double row = std::nearbyint(s * data_->sampleRateHz);
    if (row >= static_cast<double>(rows)) {
        return buffer_.timeAt(rows - 1) + data_->tau0();
    }
    return buffer_.timeAt(static_cast<std::size_t>(std::max(0.0, row)));
}

void RangeSelection::analyseLongestStill() {
    if (motion_) {
        setRange(timeAt(motion_->longestStill.startS), timeAt(motion_->longestStill.endS));
    }
}

void RangeSelection::setRange(double fromS, double toS) {
    if (!data_ || buffer_.size() == 0) {
        return;
    }
    if (toS < fromS) {
        std::swap(fromS, toS);
    }
    auto [first, end] = buffer_.indexRange(fromS, toS);
    end = std::min(end, buffer_.size());
    if (end < first + kMinRows) {
        rangeBanner_->setText(tr("%1 to %2 s holds %3 rows: too few to analyse (at least %4); "
                                 "the whole recording is analysed.")
                                  .arg(seconds(fromS), seconds(toS))
                                  .arg(end - first)
                                  .arg(kMinRows));
        rangeBanner_->show();
        range_ = committed_;
        draw();
        return;
    }
    if (first == 0 && end == buffer_.size()) {
        resetRange();
        return;
    }
    range_ = std::pair{fromS, toS};
    committed_ = range_;
    allan_.setRowRange(first, end == buffer_.size() ? 0 : end);
    QSettings().setValue(
        settingsKey(), QStringList{QString::number(fromS, 'g', 17), QString::number(toS, 'g', 17)});
    showRangeBanner();
    draw();
}

void RangeSelection::resetRange() {
    range_.reset();
    committed_.reset();
    allan_.setRowRange(0, 0);
    if (data_) {
        QSettings().remove(settingsKey());
    }
    rangeBanner_->hide();
    draw();
}

void RangeSelection::showRangeBanner() {
    const auto [first, end] = allan_.rowRange();
    const std::size_t last = end == 0 ? buffer_.size() : end;
    rangeBanner_->setText(tr("Analysed: %1 to %2 s (rows %3 to %4 of %5). Shift+drag on the time "
                             "series to choose another range.")
                              .arg(seconds(range_->first), seconds(range_->second))
                              .arg(first)
                              .arg(last)
                              .arg(buffer_.size()));
    rangeBanner_->show();
}

void RangeSelection::draw() {
    QCustomPlot* plot = series_.plot();
    shades_.clear(*plot);
    if (motion_) {
        for (const analysis::TimeSegment& m : motion_->moving) {
            shades_.add(*plot, timeAt(m.startS), timeAt(m.endS), QColor(255, 140, 0, 60));
        }
    }
    if (range_) {
        shades_.add(*plot, range_->first, range_->second, QColor(40, 110, 220, 45));
    }
    plot->replot(QCustomPlot::rpQueuedReplot);
}

bool RangeSelection::eventFilter(QObject* watched, QEvent* event) {
    // The type first: the plot sends other events (ChildRemoved) while it is destroyed, when
    // it must not be asked for its axis rects.
    const auto type = event->type();
    if (type != QEvent::MouseButtonPress && type != QEvent::MouseMove &&
        type != QEvent::MouseButtonRelease) {
        return QObject::eventFilter(watched, event);
    }
    QCustomPlot* plot = series_.plot();
    if (watched != plot || !data_ || plot->axisRects().isEmpty()) {
        return QObject::eventFilter(watched, event);
    }
    auto* mouse = static_cast<QMouseEvent*>(event);
    const double t =
        plot->axisRects().front()->axis(QCPAxis::atBottom)->pixelToCoord(mouse->position().x());
    if (type == QEvent::MouseButtonPress && mouse->button() == Qt::LeftButton &&
        (mouse->modifiers() & Qt::ShiftModifier)) {
        dragStart_ = t; // Shift+drag selects; a plain drag still pans
        return true;
    }
    if (!dragStart_) {
        return QObject::eventFilter(watched, event);
    }
    if (type == QEvent::MouseMove) {
        range_ = std::pair{std::min(*dragStart_, t), std::max(*dragStart_, t)};
        draw(); // the shading follows the mouse; the analysis waits for the release
        return true;
    }
    if (type == QEvent::MouseButtonRelease) {
        const double from = *dragStart_;
        dragStart_.reset();
        setRange(std::min(from, t), std::max(from, t));
        return true;
    }
    return QObject::eventFilter(watched, event);
}

} // namespace imutester::ui
