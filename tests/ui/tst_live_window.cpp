// The real window on the simulated board: samples arrive, pause loses no rows, the statistic
// switches, and the oversampling banner appears for a magnetometer polled faster than its ODR.
#include "AllanView.h"
#include "Banner.h"
#include "ConnectionBar.h"
#include "MainWindow.h"
#include "TimeSeriesView.h"

#include "serial/SimulatedTransport.h"

#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTest>

#include <qcustomplot.h>

using namespace imutester;

class TestLiveWindow : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void samplesArriveInThePlots();
    void pauseAndResumeLoseNoRows();
    void switchStatistic();
    void livePointsCarryIntervals();
    void oversamplingBanner_data();
    void oversamplingBanner();
    void portErrorShownOnce();

private:
    QTemporaryDir dir_;
};

namespace {
const QString kSim = QString::fromLatin1(serial::kSimulatedPortName);

sim::BoardConfig board(double pollHz, double magOdrHz) {
    sim::BoardConfig c;
    c.pollHz = pollHz;
    c.accelOdrHz = 100.0; // at or above the polling rates used here: no repeats
    c.gyroOdrHz = 100.0;
    c.magOdrHz = magOdrHz;
    c.seed = 6;
    return c;
}
} // namespace

void TestLiveWindow::initTestCase() {
    QStandardPaths::setTestModeEnabled(true);
    QVERIFY(dir_.isValid());
}

void TestLiveWindow::samplesArriveInThePlots() {
    ui::MainWindow window;
    window.setRecordingFolder(dir_.path());
    window.setSimulatorConfig(board(1000.0, 75.0), 1.0);
    window.show();
    window.connectToPort(kSim, 115200);
    QVERIFY(window.windowTitle().startsWith(QStringLiteral("IMUTester")));
    QVERIFY(QTest::qWaitFor([&] { return window.timeSeriesBuffer().size() >= 500; }, 10000));
    QVERIFY(window.connectionBar()->state() == ui::ConnectionBar::State::Streaming);
    QVERIFY(window.connectionBar()->countersText().contains(QStringLiteral("rows")));
    QTest::qWait(100); // one more display tick
    QVERIFY(window.timeSeriesView()->drawnPoints(QStringLiteral("gx")) > 100);
    QVERIFY(window.timeSeriesView()->drawnPoints(QStringLiteral("|B|")) > 100);
    // Gravity on the resting board: |a| about 1 g in physical units.
    const ui::TimeSeriesBuffer& b = window.timeSeriesBuffer();
    const auto& cols = b.columns();
    const std::size_t last = b.size() - 1;
    const double ax = b.valueAt(0, last) * cols[0].scale;
    const double ay = b.valueAt(1, last) * cols[1].scale;
    const double az = b.valueAt(2, last) * cols[2].scale;
    QVERIFY(std::abs(std::sqrt(ax * ax + ay * ay + az * az) - 1.0) < 0.1);
    // The device rate, from the board's timestamps.
    QVERIFY(std::abs(window.session()->counters().decoder.rateHz() - 1000.0) < 5.0);
    window.disconnectFromPort();
    QVERIFY(window.connectionBar()->state() == ui::ConnectionBar::State::Disconnected);
}

void TestLiveWindow::pauseAndResumeLoseNoRows() {
    ui::MainWindow window;
    window.setRecordingFolder(dir_.path());
    window.setSimulatorConfig(board(1000.0, 75.0), 1.0);
    window.show();
    window.connectToPort(kSim, 115200);
    QVERIFY(QTest::qWaitFor([&] { return window.timeSeriesBuffer().size() >= 300; }, 10000));
    ui::TimeSeriesView* view = window.timeSeriesView();
    view->setPaused(true);
    QTest::qWait(50);
    const auto frozenRange = view->visibleRange();
    const int frozenPoints = view->drawnPoints(QStringLiteral("gx"));
    const std::size_t rowsAtPause = window.timeSeriesBuffer().size();
    QTest::qWait(600);
    // The plot stands still while acquisition goes on.
    QCOMPARE(view->visibleRange(), frozenRange);
    QCOMPARE(view->drawnPoints(QStringLiteral("gx")), frozenPoints);
    QVERIFY(window.timeSeriesBuffer().size() > rowsAtPause + 300);
    view->setPaused(false);
    QTest::qWait(100);
    // Following again: the rows that came while paused are drawn.
    QVERIFY(view->drawnPoints(QStringLiteral("gx")) > frozenPoints);
    window.disconnectFromPort();

    // Every row the board sent is in the view's buffer, in order, and in the recording.
    const std::vector<std::uint64_t>& seq = window.timeSeriesBuffer().sequence();
    QVERIFY(seq.size() > 900);
    for (std::size_t i = 1; i < seq.size(); ++i) {
        QCOMPARE(seq[i], seq[i - 1] + 1);
    }
    QFile recording(window.recordingPath());
    QVERIFY(recording.open(QIODevice::ReadOnly | QIODevice::Text));
    std::size_t dataRows = 0;
    while (!recording.atEnd()) {
        const QByteArray line = recording.readLine();
        dataRows += !line.startsWith('#') && !line.startsWith("seq") && !line.trimmed().isEmpty();
    }
    QCOMPARE(dataRows, seq.size());
}

// Issue 15 item 2: live points had dev_low = dev_high = dev and edf 0. Now each carries the
// EDF of its factor over the samples so far and a two-sided interval around it, and the
// noise terms come from the running variances.
void TestLiveWindow::livePointsCarryIntervals() {
    ui::MainWindow window;
    window.setRecordingFolder(dir_.path());
    // Polled at 100 Hz, below the gyroscope's 800 Hz output rate: no repeated readings, so
    // its curve is white noise from m = 1 on.
    window.setSimulatorConfig(board(100.0, 75.0), 20.0);
    window.setAnalysisInterval(300);
    window.show();
    window.connectToPort(kSim, 115200);
    ui::AllanView* allan = window.allanView();
    const auto gx = [&]() -> const analysis::AllanChannelResult* {
        for (const analysis::AllanChannelResult& c : allan->result().channels) {
            if (c.name == "gx" && c.deviation.points.size() >= 6) {
                return &c;
            }
        }
        return nullptr;
    };
    QVERIFY(QTest::qWaitFor([&] { return gx() != nullptr && gx()->fit.has_value(); }, 20000));
    const analysis::AllanChannelResult& c = *gx();
    QCOMPARE(c.deviation.confidence, 0.683);
    for (const allan::DeviationPoint& p : c.deviation.points) {
        QVERIFY2(p.edf > 0.0, qPrintable(QString("m=%1").arg(p.m)));
        QVERIFY2(p.devLow < p.dev && p.dev < p.devHigh, qPrintable(QString("m=%1").arg(p.m)));
    }
    // More terms, more degrees of freedom: the interval at m = 1 is the narrowest.
    const allan::DeviationPoint& first = c.deviation.points.front();
    const allan::DeviationPoint& last = c.deviation.points.back();
    QVERIFY(first.edf > last.edf);
    QVERIFY((first.devHigh - first.devLow) / first.dev < (last.devHigh - last.devLow) / last.dev);
    // The gyroscope's white noise: alpha 0 (white FM) at the short end.
    QCOMPARE(first.alpha, 0);
    QCOMPARE(c.fit->samples, c.deviation.samples); // fitted to the same rows
    window.disconnectFromPort();
}

void TestLiveWindow::switchStatistic() {
    ui::MainWindow window;
    window.setRecordingFolder(dir_.path());
    window.setSimulatorConfig(board(100.0, 75.0), 10.0);
    window.setAnalysisInterval(300);
    window.show();
    window.connectToPort(kSim, 115200);
    ui::AllanView* allan = window.allanView();
    QVERIFY(QTest::qWaitFor(
        [&] {
            return !allan->result().channels.empty() &&
                   allan->curve(QStringLiteral("gx")) != nullptr &&
                   allan->curve(QStringLiteral("gx"))->dataCount() >= 4;
        },
        15000));
    QCOMPARE(allan->result().settings.statistic, allan::Statistic::Oadev);
    const double oadev1 = allan->curve(QStringLiteral("gx"))->dataMainValue(0);
    allan->setStatistic(allan::Statistic::Mdev);
    QVERIFY(QTest::qWaitFor(
        [&] {
            return allan->result().settings.statistic == allan::Statistic::Mdev &&
                   allan->curve(QStringLiteral("gx")) != nullptr &&
                   allan->curve(QStringLiteral("gx"))->dataCount() >= 3;
        },
        15000));
    // At m = 1 MDEV equals ADEV: the same white noise level, within the estimate's spread.
    const double mdev1 = allan->curve(QStringLiteral("gx"))->dataMainValue(0);
    QVERIFY(mdev1 > 0.7 * oadev1 && mdev1 < 1.3 * oadev1);
    QVERIFY(allan->result().channels.front().deviation.points.front().m == 1);
    window.disconnectFromPort();
}

void TestLiveWindow::oversamplingBanner_data() {
    QTest::addColumn<double>("pollHz");
    QTest::addColumn<bool>("expectBanner");
    QTest::newRow("mag 15 Hz polled at 75 Hz") << 75.0 << true;
    QTest::newRow("mag 15 Hz polled at 15 Hz") << 15.0 << false;
}

void TestLiveWindow::oversamplingBanner() {
    QFETCH(double, pollHz);
    QFETCH(bool, expectBanner);
    ui::MainWindow window;
    window.setRecordingFolder(dir_.path());
    window.setSimulatorConfig(board(pollHz, 15.0), 40.0);
    window.setAnalysisInterval(250);
    window.show();
    window.connectToPort(kSim, 115200);
    ui::AllanView* allan = window.allanView();
    // Enough samples for a verdict: 3000 polls (a minute and more of board time).
    QVERIFY(QTest::qWaitFor(
        [&] {
            return window.timeSeriesBuffer().size() >= 3000 && !allan->result().sensors.empty() &&
                   allan->result().channels.front().deviation.samples >= 3000;
        },
        30000));
    const auto& sensors = allan->result().sensors;
    const auto mag = std::find_if(sensors.begin(), sensors.end(), [](const auto& s) {
        return s.sensor == noise::Sensor::Magnetometer;
    });
    QVERIFY(mag != sensors.end());
    QVERIFY(mag->determined);
    QCOMPARE(mag->oversampled, expectBanner);
    const QStringList banners = allan->bannerTexts();
    // On screen, not only built (the banners' box is shown once they are all in it).
    const auto built = allan->findChildren<ui::Banner*>(QStringLiteral("oversamplingBanner"));
    QCOMPARE(std::count_if(built.begin(), built.end(),
                           [](const ui::Banner* b) { return b->isVisible() && b->height() > 0; }),
             expectBanner ? 1 : 0);
    if (expectBanner) {
        QCOMPARE(banners.size(), 1);
        QVERIFY2(banners[0].startsWith(QStringLiteral("Magnetometer: 80 % of readings repeat")),
                 qPrintable(banners[0]));
        QVERIFY(
            banners[0].contains(QStringLiteral("refreshes at about 15 Hz while polled at 75 Hz")));
        QVERIFY(banners[0].endsWith(QStringLiteral("Its Allan plot is not applicable.")));
        QVERIFY(std::abs(mag->refreshRatio - 5.0) < 0.3);
        // The overlays appear on request.
        allan->setShowRepaired(true);
        allan->setShowModel(true);
        QVERIFY(allan->overlay(QStringLiteral("mx repaired")) != nullptr);
        QVERIFY(allan->overlay(QStringLiteral("mx model")) != nullptr);
        // Model at m = 1 equals the curve's level within the estimate's spread.
        QCPGraph* model = allan->overlay(QStringLiteral("mx model"));
        QCPGraph* curve = allan->curve(QStringLiteral("mx"));
        QVERIFY(model->dataMainValue(0) > 0.7 * curve->dataMainValue(0));
        QVERIFY(model->dataMainValue(0) < 1.3 * curve->dataMainValue(0));
    } else {
        QVERIFY2(banners.isEmpty(), qPrintable(banners.join('|')));
        QVERIFY(mag->repeatFraction < 0.1);
    }
    window.disconnectFromPort();
}

void TestLiveWindow::portErrorShownOnce() {
    ui::MainWindow window;
    window.setRecordingFolder(dir_.path());
    window.show();
    QSignalSpy errors(&window, &ui::MainWindow::openFailed);
    window.connectToPort(QStringLiteral("/dev/imutester-no-such-port"), 115200);
    QTest::qWait(1500); // the session retries meanwhile
    QCOMPARE(errors.count(), 1);
    QVERIFY(window.errorText().contains(QStringLiteral("/dev/imutester-no-such-port")));
    window.disconnectFromPort();
}

QTEST_MAIN(TestLiveWindow)
#include "tst_live_window.moc"
