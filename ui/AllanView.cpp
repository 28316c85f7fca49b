#include "AllanView.h"

#include "Banner.h"
#include "ElidedLabel.h"
#include "NoiseTermText.h"
#include "PlotStyle.h"

#include "noise/NoiseUnits.h"

#include <QCheckBox>
#include <QComboBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QMenu>
#include <QScrollBar>
#include <QSplitter>
#include <QTabBar>
#include <QTabWidget>
#include <QTableWidget>
#include <QTimer>
#include <QToolButton>
#include <QToolTip>
#include <QVBoxLayout>
#include <QtConcurrent>

#include <qcustomplot.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace imutester::ui {
namespace {

// The reference slopes of IEEE Std 952 Annex C on a log-log Allan plot and the noise each one
// stands for (for a gyroscope; the accelerometer's words are in brackets).
struct ReferenceSlope {
    double slope;
    const char* label;  // at the guide's end, small: only the slope
    const char* legend; // in the legend, below the plot: what it stands for
    Qt::PenStyle pen;
};
constexpr ReferenceSlope kSlopes[] = {
    {-1.0, "\u22121", "\u22121 quantization", Qt::DashDotDotLine},
    {-0.5, "\u2212\u00bd", "\u2212\u00bd white noise (ARW, VRW)", Qt::DashLine},
    {0.0, "0", "0 bias instability", Qt::DotLine},
    {0.5, "+\u00bd", "+\u00bd rate random walk", Qt::DashDotLine},
    {1.0, "+1", "+1 rate ramp", Qt::DashDotDotLine},
};

QString formatValue(double v) {
    return QString::number(v, 'g', 4);
}

// What the noise identification's alpha (S_y(f) ~ f^alpha) is called (SP 1065, Table 5).
QString noiseName(int alpha) {
    switch (alpha) {
    case 2:
        return QObject::tr("white PM");
    case 1:
        return QObject::tr("flicker PM");
    case 0:
        return QObject::tr("white FM");
    case -1:
        return QObject::tr("flicker FM");
    case -2:
        return QObject::tr("random-walk FM");
    default:
        break;
    }
    return QString();
}

QString upperName(allan::Statistic statistic) {
    const std::string_view name = allan::statisticName(statistic);
    return QString::fromLatin1(name.data(), static_cast<qsizetype>(name.size())).toUpper();
}

} // namespace

AllanView::AllanView(QWidget* parent)
    : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    layout->setSpacing(4);

    auto* controls = new QHBoxLayout;
    controls->addWidget(new QLabel(tr("Statistic:"), this));
    statistic_ = new QComboBox(this);
    statistic_->setObjectName(QStringLiteral("statisticCombo"));
    for (const allan::Statistic s : allan::kAllStatistics) {
        statistic_->addItem(upperName(s), static_cast<int>(s));
    }
    statistic_->setCurrentIndex(statistic_->findData(static_cast<int>(allan::Statistic::Oadev)));
    statistic_->setToolTip(tr("The stability statistic of NIST SP 1065"));
    controls->addWidget(statistic_);

    controls->addWidget(new QLabel(tr("\u03c4 grid:"), this));
    grid_ = new QComboBox(this);
    grid_->setObjectName(QStringLiteral("gridCombo"));
    grid_->addItem(tr("Octave (1, 2, 4, \u2026)"), QStringLiteral("octave"));
    grid_->addItem(tr("Decade (1, 2, 4, 10, \u2026)"), QStringLiteral("decade"));
    grid_->addItem(tr("10 per decade"), QStringLiteral("log:10"));
    grid_->addItem(tr("20 per decade"), QStringLiteral("log:20"));
    grid_->addItem(tr("Every \u03c4 (slow)"), QStringLiteral("all"));
    controls->addWidget(grid_);

    channelsButton_ = new QToolButton(this);
    channelsButton_->setObjectName(QStringLiteral("channelsButton"));
    channelsButton_->setText(tr("Channels"));
    channelsButton_->setPopupMode(QToolButton::InstantPopup);
    channelsButton_->setMenu(new QMenu(channelsButton_));
    controls->addWidget(channelsButton_);

    controls->addStretch(1);
    layout->addLayout(controls);
    // A second row, so the pane fits beside the time series on a 1280 px screen.
    controls = new QHBoxLayout;
    errorBars_ = new QCheckBox(tr("Error bars"), this);
    errorBars_->setObjectName(QStringLiteral("errorBarsCheck"));
    errorBars_->setChecked(true);
    controls->addWidget(errorBars_);
    slopes_ = new QCheckBox(tr("Reference slopes"), this);
    slopes_->setChecked(true);
    controls->addWidget(slopes_);
    resetZoom_ = new QToolButton(this);
    resetZoom_->setObjectName(QStringLiteral("resetZoomButton"));
    resetZoom_->setText(tr("Reset zoom"));
    resetZoom_->setToolTip(tr("Show every point again (a zoom or pan stays over refreshes "
                              "until reset; double-click the plot does the same)"));
    resetZoom_->setEnabled(false);
    connect(resetZoom_, &QToolButton::clicked, this, &AllanView::resetZoom);
    controls->addWidget(resetZoom_);
    // "Computing…" or the channels' errors: elided, so a long error never widens the window.
    status_ = new ElidedLabel(this);
    status_->setObjectName(QStringLiteral("allanStatus"));
    status_->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
    controls->addWidget(status_, 1);
    cancel_button_ = new QToolButton(this);
    cancel_button_->setObjectName(QStringLiteral("allanCancel"));
    cancel_button_->setText(tr("Cancel"));
    cancel_button_->setToolTip(tr("Stop the analysis (takes effect after the current channel)"));
    cancel_button_->hide();
    connect(cancel_button_, &QToolButton::clicked, this, [this] {
        pending_ = false;
        if (cancel_) {
            cancel_->store(true);
        }
        status_->setText(tr("Cancelled"));
        cancel_button_->hide();
    });
    controls->addWidget(cancel_button_);
    layout->addLayout(controls);

    // The banners live in a box of their own, hidden while it is rebuilt and shown once: each
    // banner shown on its own relaid the whole window and resized (so replotted) the plot:
    // 38 ms of the GUI thread for the two banners of the first live verdict.
    bannerBox_ = new QWidget(this);
    bannerBox_->setObjectName(QStringLiteral("oversamplingBanners"));
    bannerBox_->setVisible(false);
    banners_ = new QVBoxLayout(bannerBox_);
    banners_->setContentsMargins(0, 0, 0, 0);
    banners_->setSpacing(2);
    layout->addWidget(bannerBox_);

    plot_ = new QCustomPlot(this);
    plot_->setObjectName(QStringLiteral("allanPlot"));
    plot_->setAccessibleName(tr("Allan deviation plot"));
    plot_->setMinimumSize(320, 240);
    plot_->setInteractions(QCP::iRangeDrag | QCP::iRangeZoom);
    for (QCPAxis* axis : {plot_->xAxis, plot_->yAxis}) {
        axis->setScaleType(QCPAxis::stLogarithmic);
        QSharedPointer<QCPAxisTickerLog> ticker(new QCPAxisTickerLog);
        axis->setTicker(ticker);
        axis->setNumberFormat(QStringLiteral("eb"));
        axis->setNumberPrecision(0);
        axis->grid()->setSubGridVisible(true);
    }
    plot_->xAxis->setLabel(tr("averaging time \u03c4 (s)"));
    plot_->yAxis->setLabel(tr("deviation"));
    // The legend below the axes, never over the long-tau end where bias instability is read
    // (issue 15), in the window and in exported images alike.
    plot_->legend->setVisible(true);
    plot_->axisRect()->insetLayout()->take(plot_->legend);
    plot_->plotLayout()->addElement(1, 0, plot_->legend);
    plot_->plotLayout()->setRowStretchFactor(1, 0.001);
    plot_->legend->setFillOrder(QCPLayoutGrid::foColumnsFirst);
    plot_->legend->setWrap(3);
    plot_->legend->setBorderPen(Qt::NoPen);
    plot_->legend->setMargins(QMargins(4, 0, 4, 2));
    PlotStyle::apply(plot_);
    // A zoom or pan is the user's: kept over refreshes until Reset zoom (issue 15).
    for (QCPAxis* axis : {plot_->xAxis, plot_->yAxis}) {
        connect(axis, qOverload<const QCPRange&>(&QCPAxis::rangeChanged), this, [this] {
            if (!drawing_) {
                zoomed_ = true;
                resetZoom_->setEnabled(true);
            }
        });
    }
    connect(plot_, &QCustomPlot::mouseDoubleClick, this, [this] { resetZoom(); });
    connect(plot_, &QCustomPlot::mouseMove, this, [this](QMouseEvent* event) {
        const QString tip = pointToolTipAt(event->position());
        if (tip.isEmpty()) {
            QToolTip::hideText();
        } else {
            QToolTip::showText(event->globalPosition().toPoint(), tip, plot_);
        }
    });

    readouts_ = new QTableWidget(0, 7, this);
    readouts_->setObjectName(QStringLiteral("allanReadouts"));
    readouts_->setHorizontalHeaderLabels({tr("Channel"), tr("Samples"), tr("Leftmost \u03c4 (s)"),
                                          tr("Leftmost \u03c3"), tr("Minimum \u03c3"),
                                          tr("\u03c4 at minimum (s)"), tr("Unit")});
    readouts_->verticalHeader()->setVisible(false);
    readouts_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    readouts_->horizontalHeader()->setStretchLastSection(true);
    readouts_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    readouts_->setAccessibleName(tr("Allan readouts"));
    auto* tabs = new QTabWidget(this);
    tabs->setObjectName(QStringLiteral("allanTables"));
    tabs->addTab(readouts_, tr("Readouts"));
    terms_ = new QTableWidget(0, 6, this);
    terms_->setObjectName(QStringLiteral("noiseTerms"));
    // Two-line headers sized to their contents: a narrow pane scrolls rather than cutting a
    // header or a value (issue 15).
    terms_->setHorizontalHeaderLabels({tr("Channel"), tr("Q\nquantization"), tr("N\nwhite noise"),
                                       tr("B\nbias instability"), tr("K\nrate random walk"),
                                       tr("R\nrate ramp")});
    terms_->verticalHeader()->setVisible(false);
    terms_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    terms_->setHorizontalScrollMode(QAbstractItemView::ScrollPerPixel);
    terms_->setWordWrap(false);
    terms_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    terms_->setAccessibleName(tr("Noise terms"));
    terms_->setToolTip(tr("IEEE Std 952 noise terms fitted to the overlapping Allan variance "
                          "(68 % uncertainty; an unresolved term shows its 97.7 % upper limit)"));
    tabs->addTab(terms_, tr("Noise terms (IEEE 952)"));
    // The plot and the tables share the height at a handle the user can move: nine channels'
    // rows fit when the tables are given the room.
    auto* split = new QSplitter(Qt::Vertical, this);
    split->setObjectName(QStringLiteral("allanSplitter"));
    split->addWidget(plot_);
    split->addWidget(tabs);
    split->setStretchFactor(0, 3);
    split->setStretchFactor(1, 1);
    split->setSizes({700, 230}); // the plot first; applied in proportion when laid out
    split->setChildrenCollapsible(false);
    layout->addWidget(split, 1);
    // The noise terms need the rows of every channel: choosing their tab gives the tables the
    // height those rows take (the plot keeping its room; the handle still moves), and the readouts
    // give the plot its room back.
    auto readoutsHeight = std::make_shared<int>(0); // the tables' height before the terms
    connect(
        tabs, &QTabWidget::currentChanged, this, [this, split, tabs, readoutsHeight](int index) {
            const int total = split->sizes().value(0) + split->sizes().value(1);
            if (total <= 0) {
                return;
            }
            int wanted = *readoutsHeight > 0 ? *readoutsHeight : split->sizes().value(1);
            if (tabs->widget(index) == terms_) {
                *readoutsHeight = split->sizes().value(1);
                wanted = tabs->tabBar()->sizeHint().height() +
                         terms_->horizontalHeader()->height() +
                         terms_->horizontalScrollBar()->sizeHint().height() + 8;
                for (int r = 0; r < terms_->rowCount(); ++r) {
                    wanted += terms_->rowHeight(r);
                }
                wanted = std::max(wanted, split->sizes().value(1));
            }
            // At most 60 % of the pane while the plot keeps 260 px, and half of it in any case.
            wanted = std::min(wanted, std::max(total / 2, std::min(total * 3 / 5, total - 260)));
            split->setSizes({total - wanted, wanted});
        });

    connect(statistic_, &QComboBox::currentIndexChanged, this, &AllanView::recompute);
    connect(grid_, &QComboBox::currentIndexChanged, this, &AllanView::recompute);
    connect(errorBars_, &QCheckBox::toggled, this, &AllanView::draw);
    connect(slopes_, &QCheckBox::toggled, this, &AllanView::draw);
    connect(&watcher_, &QFutureWatcher<analysis::AllanJobResult>::finished, this,
            &AllanView::finished);
}

AllanView::~AllanView() {
    if (cancel_) {
        cancel_->store(true);
    }
    // The job owns copies of its inputs; wait so it does not outlive the watcher.
    watcher_.waitForFinished();
}

void AllanView::setChannels(std::vector<analysis::AllanChannelInput> channels, double tau0,
                            const QStringList& checked) {
    live_ = false;
    liveNames_.clear();
    zoomed_ = false; // another source: its own ranges
    resetZoom_->setEnabled(false);
    channels_ = std::move(channels);
    tau0_ = tau0;
    sourceChanged_ = true;
    checked_.clear();
    for (const analysis::AllanChannelInput& c : channels_) {
        const QString name = QString::fromStdString(c.name);
        if (checked.isEmpty() || checked.contains(name)) {
            checked_ << name;
        }
    }
    rebuildChannelMenu();
    recompute();
}

void AllanView::clear() {
    channels_.clear();
    checked_.clear();
    shown_ = {};
    rebuildChannelMenu();
    draw();
}

analysis::AllanSettings AllanView::settings() const {
    analysis::AllanSettings s;
    s.statistic = static_cast<allan::Statistic>(statistic_->currentData().toInt());
    s.grid = grid_->currentData().toString().toStdString();
    s.tau0 = tau0_;
    return s;
}

void AllanView::setStatistic(allan::Statistic statistic) {
    statistic_->setCurrentIndex(statistic_->findData(static_cast<int>(statistic)));
}

void AllanView::setGrid(const QString& grid) {
    const int index = grid_->findData(grid);
    if (index >= 0) {
        grid_->setCurrentIndex(index);
    }
}

QStringList AllanView::checkedChannels() const {
    return checked_;
}

void AllanView::setChannelChecked(const QString& name, bool checked) {
    if (checked == checked_.contains(name)) {
        return;
    }
    if (checked) {
        checked_ << name;
    } else {
        checked_.removeAll(name);
    }
    rebuildChannelMenu();
    recompute();
}

QCPGraph* AllanView::curve(const QString& channel) const {
    return curves_.value(channel);
}

bool AllanView::busy() const noexcept {
    return watcher_.isRunning() || pending_;
}

void AllanView::rebuildChannelMenu() {
    QMenu* menu = channelsButton_->menu();
    menu->clear();
    for (const analysis::AllanChannelInput& c : channels_) {
        const QString name = QString::fromStdString(c.name);
        QAction* action = menu->addAction(name);
        action->setCheckable(true);
        action->setChecked(checked_.contains(name));
        connect(action, &QAction::toggled, this,
                [this, name](bool on) { setChannelChecked(name, on); });
    }
    channelsButton_->setText(tr("Channels (%1 of %2)").arg(checked_.size()).arg(channels_.size()));
}

void AllanView::recompute() {
    if (watcher_.isRunning()) {
        // Coalesce: one job at a time, the newest request wins.
        pending_ = true;
        if (cancel_) {
            cancel_->store(true);
        }
        return;
    }
    start();
}

void AllanView::start() {
    pending_ = false;
    if (live_) {
        emit settingsChanged();
        return;
    }
    std::vector<analysis::AllanChannelInput> inputs;
    bool any = false;
    for (const analysis::AllanChannelInput& c : channels_) {
        inputs.push_back(c); // shares the samples, copies nothing big
        inputs.back().analyse = checked_.contains(QString::fromStdString(c.name));
        any = any || inputs.back().analyse;
    }
    if (!any) {
        shown_ = {};
        draw();
        emit resultShown();
        return;
    }
    const analysis::AllanSettings frozen = settings();
    cancel_ = std::make_shared<std::atomic<bool>>(false);
    const std::uint64_t generation = ++generation_;
    status_->setText(tr("Computing\u2026"));
    // Progress and cancel only for an analysis longer than half a second.
    QTimer::singleShot(500, this, [this, generation] {
        if (watcher_.isRunning() && generation == generation_) {
            cancel_button_->show();
        }
    });
    // The curves are drawn as soon as the channels are done; the oversampling verdicts follow
    // with the whole result. The view outlives the job (its destructor waits for it), and Qt
    // drops the queued call if the view is gone by then.
    const auto curvesReady = [this](analysis::AllanJobResult curves) {
        QMetaObject::invokeMethod(
            this, [this, curves = std::move(curves)]() mutable { showCurves(std::move(curves)); },
            Qt::QueuedConnection);
    };
    watcher_.setFuture(QtConcurrent::run(
        [generation, frozen, inputs = std::move(inputs), cancel = cancel_, curvesReady]() {
            return analysis::runAllanJob(generation, frozen, inputs, cancel.get(), curvesReady);
        }));
}

void AllanView::setLiveMode(bool live) {
    live_ = live;
    if (live) {
        channels_.clear();
    }
}

void AllanView::setChannelNames(const QStringList& names) {
    if (names == liveNames_) {
        return;
    }
    liveNames_ = names;
    checked_ = names;
    channels_.clear();
    for (const QString& n : names) {
        analysis::AllanChannelInput c;
        c.name = n.toStdString();
        c.sensor = analysis::sensorOf(c.name);
        channels_.push_back(std::move(c));
    }
    rebuildChannelMenu();
}

void AllanView::showResult(analysis::AllanJobResult result) {
    shown_ = std::move(result);
    tau0_ = shown_.settings.tau0;
    status_->clear();
    draw();
    emit resultShown();
}

QStringList AllanView::bannerTexts() const {
    QStringList texts;
    for (QWidget* w : bannerWidgets_) {
        texts << static_cast<Banner*>(w)->text();
    }
    return texts;
}

void AllanView::setShowRepaired(bool show) {
    showRepaired_ = show;
    draw();
}

void AllanView::setShowModel(bool show) {
    showModel_ = show;
    draw();
}

QCPGraph* AllanView::overlay(const QString& name) const {
    return overlays_.value(name);
}

void AllanView::updateBanners() {
    // Rebuilt only when the words change, so the buttons keep their state between refreshes.
    QStringList wanted;
    for (const analysis::SensorOversampling& s : shown_.sensors) {
        if (s.oversampled) {
            wanted << QString::fromStdString(s.message());
        }
    }
    if (wanted == bannerTexts()) {
        return;
    }
    if (wanted.size() == static_cast<qsizetype>(bannerWidgets_.size())) {
        // The same sensors with new figures (a live refresh: "20 %" became "21 %"): the words
        // change in place. Rebuilding three styled banners took the GUI thread 30 ms.
        for (std::size_t i = 0; i < bannerWidgets_.size(); ++i) {
            static_cast<Banner*>(bannerWidgets_[i])->setText(wanted[static_cast<qsizetype>(i)]);
        }
        return;
    }
    bannerBox_->setVisible(false);
    for (QWidget* w : bannerWidgets_) {
        banners_->removeWidget(w);
        w->hide();
        w->deleteLater();
    }
    bannerWidgets_.clear();
    for (const QString& text : wanted) {
        auto* banner = new Banner(Banner::Kind::Warning, bannerBox_);
        banner->setObjectName(QStringLiteral("oversamplingBanner"));
        banner->setText(text);
        QAbstractButton* repaired = banner->addAction(
            tr("Show repaired curve"), [this](bool on) { setShowRepaired(on); }, true);
        repaired->setChecked(showRepaired_);
        repaired->setToolTip(tr("Overlay the curve with the repeated readings removed (each run "
                                "of equal readings kept once, at the longer sample period)"));
        QAbstractButton* model = banner->addAction(
            tr("Show model"), [this](bool on) { setShowModel(on); }, true);
        model->setChecked(showModel_);
        model->setToolTip(tr("Overlay the expected Allan deviation of white noise held for the "
                             "detected refresh ratio"));
        banner->setDetails(
            tr("Why the plot is distorted: the sensor delivers a new reading only every few "
               "polls; in between, the poller reads the same value again. Consecutive samples "
               "are then correlated, so the short-τ end of the Allan curve falls below the "
               "true white-noise level and bends instead of following the −½ slope. "
               "The leftmost point no longer measures the sensor's noise. Lower the polling rate "
               "to the sensor's output data rate, or analyse the repaired series."));
        banner->addAction(
            tr("Why?"), [banner](bool on) { banner->setDetailsVisible(on); }, true);
        banners_->addWidget(banner);
        bannerWidgets_.push_back(banner);
    }
    bannerBox_->setVisible(!bannerWidgets_.empty());
}

void AllanView::showCurves(analysis::AllanJobResult curves) {
    if (!watcher_.isRunning() || pending_ || curves.generation != generation_) {
        return; // superseded, or the whole result is already there
    }
    if (!sourceChanged_) {
        // The same data under new settings: its verdicts stay up until the new ones come, so
        // the banners do not blink at every change of statistic or grid.
        curves.sensors = std::move(shown_.sensors);
    }
    shown_ = std::move(curves);
    draw();
}

void AllanView::finished() {
    cancel_button_->hide();
    analysis::AllanJobResult result = watcher_.result();
    if (pending_) {
        start();
        return;
    }
    if (result.cancelled || result.generation != generation_) {
        return;
    }
    sourceChanged_ = false;
    shown_ = std::move(result);
    status_->clear();
    draw();
    emit resultShown();
}

void AllanView::draw() {
    overlays_.clear();
    slopeGraphs_.clear();
    slopeLabels_.clear();
    plot_->clearGraphs();
    plot_->clearItems();
    for (QCPErrorBars* b : bars_) {
        plot_->removePlottable(b);
    }
    bars_.clear();
    curves_.clear();

    double xMin = std::numeric_limits<double>::infinity();
    double xMax = 0.0;
    double yMin = std::numeric_limits<double>::infinity();
    double yMax = 0.0;
    QStringList units;
    QStringList errors;
    int index = 0;
    for (const analysis::AllanChannelResult& ch : shown_.channels) {
        const QString name = QString::fromStdString(ch.name);
        if (!ch.error.empty()) {
            errors << tr("%1: %2").arg(name, QString::fromStdString(ch.error));
            continue;
        }
        const QColor color = PlotStyle::channelColor(name, index++);
        QCPGraph* graph = plot_->addGraph();
        graph->setName(name);
        // Colour by axis (as in the time series), marker and line by sensor.
        const noise::Sensor sensor = sensorFor(ch.name);
        graph->setPen(
            QPen(color, 1.8, sensor == noise::Sensor::Magnetometer ? Qt::DashLine : Qt::SolidLine));
        const QCPScatterStyle::ScatterShape shape =
            sensor == noise::Sensor::Gyroscope      ? QCPScatterStyle::ssSquare
            : sensor == noise::Sensor::Magnetometer ? QCPScatterStyle::ssTriangle
                                                    : QCPScatterStyle::ssDisc;
        graph->setScatterStyle(QCPScatterStyle(shape, color, color, 6));
        QVector<double> keys;
        QVector<double> values;
        QVector<double> minus;
        QVector<double> plus;
        for (const allan::DeviationPoint& p : ch.deviation.points) {
            if (!(p.dev > 0.0)) {
                continue; // log axis: a zero deviation (constant data) cannot be drawn
            }
            keys << p.tau;
            values << p.dev;
            const bool haveInterval = p.devLow > 0.0 && p.devHigh >= p.dev;
            minus << (haveInterval ? p.dev - p.devLow : 0.0);
            plus << (haveInterval ? p.devHigh - p.dev : 0.0);
            xMin = std::min(xMin, p.tau);
            xMax = std::max(xMax, p.tau);
            yMin = std::min(yMin, haveInterval ? p.devLow : p.dev);
            yMax = std::max(yMax, haveInterval ? p.devHigh : p.dev);
        }
        graph->setData(keys, values, true);
        curves_.insert(name, graph);
        if (errorBars_->isChecked()) {
            auto* bars = new QCPErrorBars(plot_->xAxis, plot_->yAxis);
            bars->removeFromLegend();
            bars->setDataPlottable(graph);
            bars->setData(minus, plus);
            QColor barColor = color;
            barColor.setAlpha(150);
            bars->setPen(QPen(barColor, 1));
            bars->setWhiskerWidth(5);
            bars_.push_back(bars);
        }
        const QString unit = QString::fromStdString(ch.unit);
        if (!unit.isEmpty() && !units.contains(unit)) {
            units << unit;
        }
    }
    const QString stat = upperName(shown_.settings.statistic);
    plot_->yAxis->setLabel(units.isEmpty() ? stat : tr("%1 (%2)").arg(stat, units.join(", ")));
    if (xMax > 0.0) {
        autoX_ = QCPRange(xMin / 1.6, xMax * 1.6);
        autoY_ = QCPRange(yMin / 2.0, yMax * 2.0);
    } else {
        autoX_ = QCPRange(0.01, 1000);
        autoY_ = QCPRange(1e-4, 1);
    }
    if (!zoomed_) {
        drawing_ = true;
        plot_->xAxis->setRange(autoX_);
        plot_->yAxis->setRange(autoY_);
        drawing_ = false;
    }
    if (slopes_->isChecked()) {
        drawSlopes();
    }
    // Overlays of the oversampled sensors, for the channels on the plot.
    for (const analysis::SensorOversampling& s : shown_.sensors) {
        if (!s.oversampled) {
            continue;
        }
        for (const analysis::SensorOversampling::Overlay& o : s.overlays) {
            const QString name = QString::fromStdString(o.channel);
            QCPGraph* base = curves_.value(name);
            if (base == nullptr) {
                continue;
            }
            const QColor color = base->pen().color();
            if (showRepaired_ && !o.repaired.points.empty()) {
                QCPGraph* g = plot_->addGraph();
                g->setName(tr("%1 repaired").arg(name));
                g->setPen(QPen(color.darker(130), 1.5, Qt::DashLine));
                g->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssTriangle, 6));
                for (const allan::DeviationPoint& p : o.repaired.points) {
                    if (p.dev > 0.0) {
                        g->addData(p.tau, p.dev);
                    }
                }
                overlays_.insert(g->name(), g);
            }
            if (showModel_ && !o.modelDev.empty()) {
                QCPGraph* g = plot_->addGraph();
                g->setName(tr("%1 model (R = %2)").arg(name).arg(s.refreshRatio, 0, 'f', 1));
                g->setPen(QPen(color.lighter(130), 2.0, Qt::DotLine));
                for (std::size_t i = 0; i < o.modelDev.size(); ++i) {
                    g->addData(o.modelTau[i], o.modelDev[i]);
                }
                overlays_.insert(tr("%1 model").arg(name), g);
            }
        }
    }
    updateBanners();
    if (!errors.isEmpty()) {
        status_->setText(errors.join(QStringLiteral("; ")));
    }
    updateReadouts();
    describePlot();
    plot_->replot(QCustomPlot::rpQueuedReplot);
}

// What the plot shows, for a screen reader (the curves are pixels otherwise): per curve its
// range of tau and deviation and its minimum, where bias instability is read.
void AllanView::describePlot() {
    const QString stat = upperName(shown_.settings.statistic);
    QStringList parts;
    for (const analysis::AllanChannelResult& ch : shown_.channels) {
        const allan::DeviationPoint* first = nullptr;
        const allan::DeviationPoint* last = nullptr;
        const allan::DeviationPoint* lowest = nullptr;
        for (const allan::DeviationPoint& p : ch.deviation.points) {
            if (!(p.dev > 0.0)) {
                continue;
            }
            first = first == nullptr ? &p : first;
            last = &p;
            lowest = lowest == nullptr || p.dev < lowest->dev ? &p : lowest;
        }
        const QString name = QString::fromStdString(ch.name);
        if (first == nullptr) {
            parts << tr("%1: no points").arg(name);
            continue;
        }
        const QString unit =
            ch.unit.empty() ? QString() : QStringLiteral(" ") + QString::fromStdString(ch.unit);
        parts << tr("%1: %2 %3%4 at %5 s to %6%4 at %7 s, lowest %8%4 at %9 s")
                     .arg(name, stat)
                     .arg(first->dev, 0, 'g', 3)
                     .arg(unit)
                     .arg(first->tau, 0, 'g', 3)
                     .arg(last->dev, 0, 'g', 3)
                     .arg(last->tau, 0, 'g', 3)
                     .arg(lowest->dev, 0, 'g', 3)
                     .arg(lowest->tau, 0, 'g', 3);
    }
    plot_->setAccessibleDescription(parts.isEmpty() ? tr("No curves")
                                                    : parts.join(QStringLiteral("; ")));
}

void AllanView::drawSlopes() {
    // The fan is anchored on the first curve: left of the anchor the falling slopes, right of it
    // the rising ones, so each guide lies where its noise dominates a typical IMU curve. The
    // anchor is the curve's minimum when first drawn and stays at that tau over refreshes (it
    // jumped on every live refresh before issue 15) until the curve, the statistic or the
    // channel changes or the minimum moves more than an octave away.
    const analysis::AllanChannelResult* first = nullptr;
    for (const analysis::AllanChannelResult& ch : shown_.channels) {
        if (ch.error.empty() && !ch.deviation.points.empty()) {
            first = &ch;
            break;
        }
    }
    if (first == nullptr) {
        return;
    }
    std::vector<allan::DeviationPoint> pts;
    for (const allan::DeviationPoint& p : first->deviation.points) {
        if (p.dev > 0.0) {
            pts.push_back(p);
        }
    }
    if (pts.empty()) {
        return;
    }
    const auto minIt = std::min_element(pts.begin(), pts.end(),
                                        [](const auto& a, const auto& b) { return a.dev < b.dev; });
    const double tauMin = pts.front().tau;
    const double tauMax = pts.back().tau;
    const bool keep = anchor_.channel == first->name &&
                      anchor_.statistic == shown_.settings.statistic && anchor_.tau >= tauMin &&
                      anchor_.tau <= tauMax && std::abs(std::log2(minIt->tau / anchor_.tau)) <= 1.0;
    if (!keep) {
        anchor_ = {first->name, shown_.settings.statistic, minIt->tau};
    }
    // The curve's level at the anchor (log-log interpolation between its neighbours).
    const double t0 = anchor_.tau;
    const auto after = std::lower_bound(pts.begin(), pts.end(), t0,
                                        [](const auto& p, double tau) { return p.tau < tau; });
    double d0 = after == pts.end() ? pts.back().dev : after->dev;
    if (after != pts.begin() && after != pts.end() && after->tau > t0) {
        const auto before = after - 1;
        const double f = std::log(t0 / before->tau) / std::log(after->tau / before->tau);
        d0 = std::exp(std::log(before->dev) + f * (std::log(after->dev) - std::log(before->dev)));
    }
    QColor color = palette().color(QPalette::WindowText);
    color.setAlpha(110);
    QFont f = font();
    f.setPointSizeF(f.pointSizeF() * 0.85);
    const QFontMetricsF metrics(f);
    std::vector<QRectF> taken;
    for (const ReferenceSlope& s : kSlopes) {
        // The falling guides run from the leftmost tau to the anchor, the rising ones onwards.
        double a = t0;
        double b = t0;
        if (s.slope < 0.0) {
            a = tauMin;
        } else if (s.slope > 0.0) {
            b = tauMax;
        } else {
            a = std::max(tauMin, t0 / 10.0);
            b = std::min(tauMax, t0 * 10.0);
        }
        if (!(b > a)) {
            continue;
        }
        QCPGraph* g = plot_->addGraph();
        g->setName(QString::fromUtf8(s.legend));
        g->setPen(QPen(color, 1, s.pen));
        g->setData({a, b}, {d0 * std::pow(a / t0, s.slope), d0 * std::pow(b / t0, s.slope)}, true);
        slopeGraphs_.push_back(g);
        // Only the slope at the guide's end, where the curve is not: its meaning is in the legend.
        // A label that would overlap another is left out.
        const double lx = s.slope < 0.0 ? a : b;
        const double ly = d0 * std::pow(lx / t0, s.slope);
        const QString text = QString::fromUtf8(s.label);
        const QPointF at(plot_->xAxis->coordToPixel(lx), plot_->yAxis->coordToPixel(ly));
        const QSizeF size = metrics.size(Qt::TextSingleLine, text) + QSizeF(4, 2);
        const QRectF rect =
            s.slope < 0.0 ? QRectF(at.x(), at.y() - size.height(), size.width(), size.height())
                          : QRectF(at.x() - size.width(), at.y() - size.height(), size.width(),
                                   size.height());
        const bool laidOut = plot_->axisRect()->width() > 50; // pixels mean something
        if (laidOut && std::any_of(taken.begin(), taken.end(),
                                   [&](const QRectF& r) { return r.intersects(rect); })) {
            continue;
        }
        taken.push_back(rect);
        auto* label = new QCPItemText(plot_);
        label->setClipToAxisRect(true);
        label->position->setCoords(lx, ly);
        label->setPositionAlignment((s.slope < 0.0 ? Qt::AlignLeft : Qt::AlignRight) |
                                    Qt::AlignBottom);
        label->setText(text);
        label->setColor(color.darker(100));
        label->setFont(f);
        slopeLabels_.push_back(label);
    }
}

noise::Sensor AllanView::sensorFor(const std::string& channel) const {
    for (const analysis::AllanChannelInput& c : channels_) {
        if (c.name == channel) {
            return c.sensor;
        }
    }
    return analysis::sensorOf(channel);
}

void AllanView::resetZoom() {
    zoomed_ = false;
    resetZoom_->setEnabled(false);
    drawing_ = true;
    plot_->xAxis->setRange(autoX_);
    plot_->yAxis->setRange(autoY_);
    drawing_ = false;
    draw(); // the slope labels' placement depends on the ranges
}

QString AllanView::pointToolTip(const QString& channel, int index) const {
    for (const analysis::AllanChannelResult& ch : shown_.channels) {
        if (QString::fromStdString(ch.name) != channel) {
            continue;
        }
        std::vector<const allan::DeviationPoint*> drawn;
        for (const allan::DeviationPoint& p : ch.deviation.points) {
            if (p.dev > 0.0) {
                drawn.push_back(&p); // the graph's points: the positive ones
            }
        }
        if (index < 0 || index >= static_cast<int>(drawn.size())) {
            return {};
        }
        const allan::DeviationPoint& p = *drawn[static_cast<std::size_t>(index)];
        const QString unit =
            ch.unit.empty() ? QString() : QStringLiteral(" ") + QString::fromStdString(ch.unit);
        QStringList lines;
        lines << tr("%1   %2").arg(channel, upperName(shown_.settings.statistic));
        lines << tr("\u03c4 = %1 s   (m = %2)").arg(formatValue(p.tau)).arg(p.m);
        lines << tr("\u03c3 = %1%2").arg(formatValue(p.dev), unit);
        if (p.devLow > 0.0 && p.devHigh >= p.dev) {
            lines << tr("%1 % interval: %2 \u2026 %3%4   (edf %5)")
                         .arg(std::round(ch.deviation.confidence * 1000.0) / 10.0)
                         .arg(formatValue(p.devLow), formatValue(p.devHigh), unit)
                         .arg(p.edf, 0, 'f', 1);
        } else {
            lines << tr("no confidence interval for this point");
        }
        lines << tr("n = %1 terms").arg(p.n);
        const QString noise = noiseName(p.alpha);
        if (p.edf > 0.0 && !noise.isEmpty()) {
            lines << tr("noise: \u03b1 = %1 (%2)").arg(p.alpha).arg(noise);
        }
        return lines.join(QLatin1Char('\n'));
    }
    return {};
}

QString AllanView::pointToolTipAt(QPointF pixel) const {
    // The nearest drawn point of a curve within a few pixels.
    constexpr double kReach = 8.0;
    double best = kReach * kReach;
    QString channel;
    int index = -1;
    for (auto it = curves_.cbegin(); it != curves_.cend(); ++it) {
        const QCPGraph* g = it.value();
        for (int i = 0; i < g->dataCount(); ++i) {
            const double dx = plot_->xAxis->coordToPixel(g->dataMainKey(i)) - pixel.x();
            const double dy = plot_->yAxis->coordToPixel(g->dataMainValue(i)) - pixel.y();
            if (dx * dx + dy * dy < best) {
                best = dx * dx + dy * dy;
                channel = it.key();
                index = i;
            }
        }
    }
    return index < 0 ? QString() : pointToolTip(channel, index);
}

std::vector<QRectF> AllanView::slopeLabelRects() const {
    std::vector<QRectF> rects;
    for (const QCPItemText* label : slopeLabels_) {
        const QPointF at = label->position->pixelPosition();
        const QSizeF size =
            QFontMetricsF(label->font()).size(Qt::TextSingleLine, label->text()) + QSizeF(4, 2);
        const bool left = (label->positionAlignment() & Qt::AlignLeft) != 0;
        rects.emplace_back(left ? at.x() : at.x() - size.width(), at.y() - size.height(),
                           size.width(), size.height());
    }
    return rects;
}

QString AllanView::termText(int row, int column) const {
    const QTableWidgetItem* item = terms_->item(row, column);
    return item != nullptr ? item->text() : QString();
}

void AllanView::updateTerms() {
    terms_->setRowCount(0);
    // Channels whose sensor repeats readings: their terms describe the poller, not the sensor.
    QStringList oversampled;
    for (const analysis::SensorOversampling& s : shown_.sensors) {
        for (const analysis::SensorOversampling::Overlay& o : s.overlays) {
            if (s.oversampled) {
                oversampled << QString::fromStdString(o.channel);
            }
        }
    }
    for (const analysis::AllanChannelResult& ch : shown_.channels) {
        const int row = terms_->rowCount();
        terms_->insertRow(row);
        const QString name = QString::fromStdString(ch.name);
        auto* nameItem = new QTableWidgetItem(name);
        if (oversampled.contains(name)) {
            // Short, so the five terms keep the width; the tooltip and the banner say why.
            nameItem->setText(tr("%1 \u26a0").arg(name));
            nameItem->setData(Qt::AccessibleTextRole, tr("%1, repeated readings").arg(name));
            nameItem->setForeground(QColor(0xd9, 0x7a, 0x00));
            nameItem->setToolTip(tr("Most readings of %1 repeat the previous one (see the banner): "
                                    "these terms describe the polling, not the sensor.")
                                     .arg(name));
        }
        terms_->setItem(row, 0, nameItem);
        if (!ch.fit) {
            terms_->setItem(row, 1, new QTableWidgetItem(QString::fromStdString(ch.fitError)));
            continue;
        }
        // Units: the datasheet form for a known sensor unit, else the rate unit's own form.
        const std::optional<noise::RateUnit> unit = noise::parseRateUnit(ch.unit);
        int column = 1;
        for (const noise::NoiseTerm term : noise::kNoiseTerms) {
            const noise::TermEstimate& t = (*ch.fit)[term];
            QString unitText;
            double factor = 1.0;
            if (unit) {
                const noise::TermUnits u = noise::termUnits(noise::sensorOf(*unit), *unit, term);
                unitText = displayUnit(u.primary.unit);
                factor = u.primary.factor;
            } else {
                const QString base =
                    ch.unit.empty() ? tr("(unit)") : QString::fromStdString(ch.unit);
                static const char* const suffix[] = {"\u00b7s", "/\u221aHz", "", "/\u221as", "/s"};
                unitText = base + QString::fromUtf8(suffix[noise::termIndex(term)]);
            }
            QString text;
            if (t.resolved) {
                text =
                    tr("%1 %2").arg(formatEstimate(t.value * factor, t.sigma * factor), unitText);
            } else {
                text = tr("below %1 %2").arg(formatValue3(t.upperLimit * factor), unitText);
            }
            auto* item = new QTableWidgetItem(text);
            if (!t.resolved) {
                item->setForeground(palette().color(QPalette::PlaceholderText));
                item->setToolTip(tr("Not resolved: below two standard errors; the 97.7 % upper "
                                    "limit is shown"));
            }
            terms_->setItem(row, column++, item);
        }
    }
}

void AllanView::updateReadouts() {
    updateTerms();
    readouts_->setRowCount(0);
    for (const analysis::AllanChannelResult& ch : shown_.channels) {
        const int row = readouts_->rowCount();
        readouts_->insertRow(row);
        auto set = [&](int column, const QString& text) {
            readouts_->setItem(row, column, new QTableWidgetItem(text));
        };
        set(0, QString::fromStdString(ch.name));
        set(1, QString::number(static_cast<qulonglong>(ch.deviation.samples)));
        set(6, QString::fromStdString(ch.unit));
        const auto& pts = ch.deviation.points;
        if (!ch.error.empty() || pts.empty()) {
            set(2, tr("(not enough samples)"));
            continue;
        }
        const auto minIt = std::min_element(
            pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.dev < b.dev; });
        set(2, formatValue(pts.front().tau));
        set(3, formatValue(pts.front().dev));
        set(4, formatValue(minIt->dev));
        set(5, formatValue(minIt->tau));
    }
}

} // namespace imutester::ui
