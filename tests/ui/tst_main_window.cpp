// The main window opened on a file: the plotted Allan points are the engine's.
#include "AllanView.h"
#include "Banner.h"
#include "ConnectionBar.h"
#include "LiveMotion.h"
#include "LogOpenDialog.h"
#include "MainWindow.h"
#include "NoiseTermText.h"
#include "RangeSelection.h"
#include "TimeSeriesView.h"

#include "allan/Deviation.h"
#include "analysis/AllanJob.h"
#include "io/TextTable.h"
#include "logs/LogReader.h"
#include "logs/LogWriters.h"
#include "noise/NoiseModelFit.h"
#include "noise/NoiseUnits.h"
#include "serial/SimulatedTransport.h"
#include "store/SampleStore.h"
#include "support/HandledRecording.h"

#include <QApplication>
#include <QComboBox>
#include <QDialog>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QMimeData>
#include <QProcess>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QUrl>

#include <qcustomplot.h>

using namespace imutester;

class TestMainWindow : public QObject {
    Q_OBJECT
private slots:
    void titleStartsWithImutester();
    void plottedPointsAreTheEngines_data();
    void plottedPointsAreTheEngines();
    void missingFileShowsOneError();
    void openMapAnalyseHasOneModal();
    void sameAllanPointsAsTheCli_data();
    void sameAllanPointsAsTheCli();
    void noiseTermsTable();
    void dropOpensTheFileAndRemembersIt();
    void longFileIsDecimatedForTheLaidOutWidth();
    void logOpensItsImuTopicInDegrees();
    void logInRadiansAndItsTimingPanel();
    void logWithoutImuTopicSaysWhatItHas();
    void recordingTimingFromItsDeviceClock();
    void draggedRangeIsAnalysedAndKept();
    void motionBannerSelectsTheLongestStillSegment();
    void liveBoardHandledIsFoundMoving();
    void liveStillBoardShowsNoMotion();
};

namespace {
const QString kRecording = QStringLiteral(IMUTESTER_TEST_DATA "/ui/white_noise_100hz.csv");

} // namespace

void TestMainWindow::sameAllanPointsAsTheCli_data() {
    QTest::addColumn<QString>("column");
    QTest::addColumn<QString>("stat");
    QTest::addColumn<QString>("taus");
    QTest::newRow("gx oadev octave") << "gx"
                                     << "oadev"
                                     << "octave";
    QTest::newRow("gz adev decade") << "gz"
                                    << "adev"
                                    << "decade";
    QTest::newRow("mx totdev octave") << "mx"
                                      << "totdev"
                                      << "octave";
    QTest::newRow("ay ohdev log:10") << "ay"
                                     << "ohdev"
                                     << "log:10";
}

void TestMainWindow::sameAllanPointsAsTheCli() {
    QFETCH(QString, column);
    QFETCH(QString, stat);
    QFETCH(QString, taus);
    const QString cli = QStringLiteral(IMUTESTER_BIN_DIR "/imutester-cli");
    if (!QFileInfo::exists(cli)) {
        QSKIP("imutester-cli is not built");
    }
    QProcess process;
    // Issue 28: both as a user opens the file: its header's rate, physical units.
    process.start(cli, {QStringLiteral("adev"), kRecording, QStringLiteral("--column"), column,
                        QStringLiteral("--stat"), stat, QStringLiteral("--taus"), taus,
                        QStringLiteral("--format"), QStringLiteral("json")});
    QVERIFY(process.waitForFinished(20000));
    QCOMPARE(process.exitCode(), 0);
    const QJsonObject cliResult = QJsonDocument::fromJson(process.readAllStandardOutput()).object();
    const QJsonArray cliPoints = cliResult.value(QStringLiteral("points")).toArray();
    QVERIFY(cliPoints.size() >= 3);

    ui::MainWindow window;
    window.show();
    QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
    analysis::ColumnMapping mapping;
    mapping.columns = {column.toStdString()};
    mapping.sampleRateHz = 0.0; // as the file proposes
    window.openFile(kRecording, mapping);
    QVERIFY(opened.wait(10000));
    ui::AllanView* view = window.allanView();
    view->setGrid(taus);
    view->setStatistic(*allan::parseStatistic(stat.toStdString()));
    QVERIFY(QTest::qWaitFor(
        [&] {
            return !view->busy() && !view->result().channels.empty() &&
                   view->result().settings.grid == taus.toStdString() &&
                   allan::statisticName(view->result().settings.statistic) == stat.toStdString();
        },
        20000));
    const auto& points = view->result().channels.at(0).deviation.points;
    QCOMPARE(static_cast<qsizetype>(points.size()), cliPoints.size());
    QCOMPARE(cliResult.value(QStringLiteral("unit")).toString(),
             QString::fromStdString(view->result().channels.at(0).unit));
    QCOMPARE(cliResult.value(QStringLiteral("rate_hz")).toDouble(), 100.0);
    QCPGraph* graph = view->curve(column);
    QVERIFY(graph != nullptr);
    for (qsizetype i = 0; i < cliPoints.size(); ++i) {
        const QJsonObject p = cliPoints[i].toObject();
        const auto& q = points[static_cast<std::size_t>(i)];
        // The CLI writes shortest round-trip numbers: equal to the last bit.
        QCOMPARE(q.tau, p.value(QStringLiteral("tau")).toDouble());
        QCOMPARE(static_cast<double>(q.m), p.value(QStringLiteral("m")).toDouble());
        QCOMPARE(static_cast<double>(q.n), p.value(QStringLiteral("n")).toDouble());
        QCOMPARE(q.dev, p.value(QStringLiteral("dev")).toDouble());
        QCOMPARE(q.devLow, p.value(QStringLiteral("dev_low")).toDouble());
        QCOMPARE(q.devHigh, p.value(QStringLiteral("dev_high")).toDouble());
        QCOMPARE(graph->dataMainValue(static_cast<int>(i)),
                 p.value(QStringLiteral("dev")).toDouble());
    }
}

void TestMainWindow::noiseTermsTable() {
    ui::MainWindow window;
    window.show();
    QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
    analysis::ColumnMapping mapping;
    mapping.columns = {"gx"};
    mapping.sampleRateHz = 100.0; // physical units: deg/s
    window.openFile(kRecording, mapping);
    QVERIFY(opened.wait(10000));
    ui::AllanView* view = window.allanView();
    QVERIFY(
        QTest::qWaitFor([&] { return !view->busy() && !view->result().channels.empty(); }, 20000));
    const analysis::AllanChannelResult& ch = view->result().channels.at(0);
    QCOMPARE(ch.unit, std::string("deg/s"));
    QVERIFY2(ch.fit.has_value(), ch.fitError.c_str());
    // The reference: the fit engine on the same samples (counts times the header's scale).
    io::TextTableOptions load;
    load.columns = {"gx"};
    io::TextTable table = io::loadTextTable(kRecording.toStdString(), load);
    for (double& v : table.columns[0]) {
        v *= 0.00875;
    }
    const noise::NoiseModelFit expected = noise::fitNoiseModel(table.columns[0], 0.01);
    const noise::TermEstimate& n = (*ch.fit)[noise::NoiseTerm::N];
    QCOMPARE(n.value, expected[noise::NoiseTerm::N].value);
    // White noise: N is resolved; sigma_1 = N / sqrt(tau0) = 30 counts * 0.00875 deg/s.
    QVERIFY(n.resolved);
    QVERIFY(std::abs(n.value / std::sqrt(0.01) - 30 * 0.00875) < 0.1 * 30 * 0.00875);
    const noise::TermUnits units = noise::termUnits(
        noise::Sensor::Gyroscope, noise::RateUnit::DegPerSecond, noise::NoiseTerm::N);
    // In the datasheet's spelling (°/√h), the uncertainty to two digits (issue 15).
    const QString cell = view->termText(0, 2);
    QVERIFY2(cell.contains(ui::displayUnit(units.primary.unit)), qPrintable(cell));
    QVERIFY(cell.startsWith(
        ui::formatEstimate(n.value * units.primary.factor, n.sigma * units.primary.factor)));
}

void TestMainWindow::dropOpensTheFileAndRemembersIt() {
    QSettings().clear();
    {
        ui::MainWindow window;
        window.show();
        QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
        QMimeData mime;
        mime.setUrls({QUrl::fromLocalFile(kRecording)});
        QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, &mime, Qt::LeftButton,
                              Qt::NoModifier);
        QApplication::sendEvent(&window, &enter);
        QVERIFY(enter.isAccepted());
        QDropEvent drop(QPointF(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
        QApplication::sendEvent(&window, &drop);
        // A dropped file asks for its column mapping: accept the proposal.
        QTimer accept;
        QObject::connect(&accept, &QTimer::timeout, [] {
            if (auto* dialog = qobject_cast<QDialog*>(QApplication::activeModalWidget())) {
                dialog->accept();
            }
        });
        accept.start(50);
        QVERIFY(opened.wait(10000));
        QCOMPARE(window.dataSet()->channels.size(), std::size_t{9}); // the recording's axes
        QCOMPARE(window.dataSet()->sampleRateHz, 100.0);             // its header's poll_hz
        QCOMPARE(window.recentFiles().value(0), QFileInfo(kRecording).absoluteFilePath());
        window.connectionBar()->setBaud(230400);
        window.close(); // saves the layout, port and baud
    }
    ui::MainWindow again;
    QCOMPARE(again.connectionBar()->baud(), 230400);
    QCOMPARE(again.recentFiles().size(), 1);
}

void TestMainWindow::titleStartsWithImutester() {
    QStandardPaths::setTestModeEnabled(true);
    ui::MainWindow window;
    window.show();
    QVERIFY(window.windowTitle().startsWith(QStringLiteral("IMUTester")));
}

void TestMainWindow::plottedPointsAreTheEngines_data() {
    QTest::addColumn<QString>("column");
    QTest::addColumn<int>("statistic");
    QTest::addColumn<QString>("grid");
    QTest::newRow("gx oadev octave") << "gx" << int(allan::Statistic::Oadev) << "octave";
    QTest::newRow("mz mdev decade") << "mz" << int(allan::Statistic::Mdev) << "decade";
    QTest::newRow("az hdev log:10") << "az" << int(allan::Statistic::Hdev) << "log:10";
}

void TestMainWindow::plottedPointsAreTheEngines() {
    QFETCH(QString, column);
    QFETCH(int, statistic);
    QFETCH(QString, grid);

    ui::MainWindow window;
    window.show();
    QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
    analysis::ColumnMapping mapping;
    mapping.columns = {column.toStdString()};
    mapping.sampleRateHz = 100.0;
    mapping.physicalUnits = false; // raw counts, as the engine below reads the file
    window.openFile(kRecording, mapping);
    QVERIFY(opened.wait(10000));
    QVERIFY(window.windowTitle().startsWith(QStringLiteral("IMUTester")));
    QVERIFY(window.windowTitle().contains(QStringLiteral("white_noise_100hz.csv")));

    ui::AllanView* view = window.allanView();
    view->setGrid(grid);
    view->setStatistic(static_cast<allan::Statistic>(statistic));
    QVERIFY(QTest::qWaitFor(
        [&] {
            return !view->busy() && !view->result().channels.empty() &&
                   view->result().settings.statistic == static_cast<allan::Statistic>(statistic) &&
                   view->result().settings.grid == grid.toStdString();
        },
        20000));

    // The reference: the engine itself on the same file and column.
    io::TextTableOptions load;
    load.columns = {column.toStdString()};
    const io::TextTable table = io::loadTextTable(kRecording.toStdString(), load);
    allan::DeviationOptions options;
    options.statistic = static_cast<allan::Statistic>(statistic);
    const allan::DeviationResult expected =
        allan::computeDeviation(table.columns[0], allan::DataKind::Rate, 0.01,
                                allan::parseAveragingGrid(grid.toStdString()), options);
    QVERIFY(expected.points.size() >= 4);

    QCPGraph* graph = view->curve(column);
    QVERIFY(graph != nullptr);
    QCOMPARE(graph->dataCount(), static_cast<int>(expected.points.size()));
    for (int i = 0; i < graph->dataCount(); ++i) {
        const allan::DeviationPoint& p = expected.points[static_cast<std::size_t>(i)];
        QCOMPARE(graph->dataMainKey(i), p.tau);
        QCOMPARE(graph->dataMainValue(i), p.dev);
    }
    const allan::DeviationResult& shown = view->result().channels.at(0).deviation;
    QCOMPARE(shown.points.front().devLow, expected.points.front().devLow);
    QCOMPARE(shown.points.back().devHigh, expected.points.back().devHigh);
}

void TestMainWindow::missingFileShowsOneError() {
    ui::MainWindow window;
    window.show();
    QSignalSpy failed(&window, &ui::MainWindow::openFailed);
    window.openFile(QStringLiteral("/nonexistent/recording.csv"), analysis::ColumnMapping{});
    QVERIFY(failed.wait(5000));
    QCOMPARE(failed.count(), 1);
    QVERIFY(window.errorText().contains(QStringLiteral("/nonexistent/recording.csv")));
    QVERIFY(window.dataSet() == nullptr);
}

// Issue 15 item 3: File > Open locked up with the "Loading..." progress dialog on top of the
// column-mapping dialog. Now the import reports in the status bar; the mapping dialog is the
// only modal window, and accepting it opens the file and analyses it. Issue 12: the file's
// channels live in its store, not in memory.
void TestMainWindow::openMapAnalyseHasOneModal() {
    ui::MainWindow window;
    window.show();
    QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
    QSignalSpy shown(window.allanView(), &ui::AllanView::resultShown);
    int modals = 0;
    QString modalClass;
    QTimer poll;
    QObject::connect(&poll, &QTimer::timeout, [&] {
        if (QWidget* modal = QApplication::activeModalWidget()) {
            int count = 0;
            for (QWidget* w : QApplication::topLevelWidgets()) {
                count += w->isVisible() && w->isModal() ? 1 : 0;
            }
            modals = std::max(modals, count);
            modalClass = QString::fromLatin1(modal->metaObject()->className());
            if (auto* dialog = qobject_cast<QDialog*>(modal)) {
                dialog->accept();
            }
        }
    });
    poll.start(20);
    window.openFile(kRecording); // no mapping given: the dialog asks
    QVERIFY(opened.wait(10000));
    poll.stop();
    QCOMPARE(modals, 1);
    QCOMPARE(modalClass, QStringLiteral("imutester::ui::ColumnMappingDialog"));
    QVERIFY(!window.isOpening());
    QVERIFY(window.dataSet() != nullptr);
    QVERIFY(!window.dataSet()->channels.empty());
    for (const analysis::Channel& c : window.dataSet()->channels) {
        QVERIFY(c.store != nullptr && c.column >= 0 && c.values == nullptr);
    }
    QVERIFY(QTest::qWaitFor([&] { return shown.count() > 0; }, 20000));
    QVERIFY(!window.allanView()->result().channels.front().deviation.points.empty());
}

// A file of a simulation (seq, t_us, gx; not a board recording) opened before the window is laid
// out: the proposed channels leave the counter and clock out, and once the plot has its width
// the trace holds one min/max pair per pixel column, not the 100 of an unsized plot.
void TestMainWindow::longFileIsDecimatedForTheLaidOutWidth() {
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("sim.csv"));
    {
        QFile f(path);
        QVERIFY(f.open(QIODevice::WriteOnly));
        QByteArray text = "# simulate imu: test\n# rate_hz: 1000\nseq,t_us,gx\n";
        for (int i = 0; i < 50000; ++i) {
            text += QByteArray::number(i) + ',' + QByteArray::number(i * 1000) + ',' +
                    QByteArray::number((i * 7919) % 101 - 50) + '\n';
        }
        f.write(text);
    }
    ui::MainWindow window;
    window.resize(1400, 900);
    QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
    window.openFile(path, analysis::ColumnMapping{{}, 0.0, true}); // blanks: as the file proposes
    window.show();
    QVERIFY(opened.wait(10000));
    ui::AllanView* view = window.allanView();
    QVERIFY(
        QTest::qWaitFor([&] { return !view->busy() && !view->result().channels.empty(); }, 20000));
    QCOMPARE(view->result().channels.size(), std::size_t(1));
    QCOMPARE(view->result().channels[0].name, std::string("gx"));
    ui::TimeSeriesView* series = window.timeSeriesView();
    QVERIFY(series->drawnPoints(QStringLiteral("seq")) < 0);
    QCPAxisRect* rect = series->plot()->axisRect(0);
    QVERIFY(QTest::qWaitFor([&] { return rect->width() > 300; }, 5000));
    const int width = rect->width();
    // 50000 rows on a few hundred columns: two points a column (an empty column adds none).
    QVERIFY(QTest::qWaitFor(
        [&] {
            const int n = series->drawnPoints(QStringLiteral("gx"));
            return n >= 2 * width - 4 && n <= 2 * width + 2;
        },
        5000));
}

namespace {

// A channel's sample k in its physical units, from memory or from its store.
double valueAt(const analysis::Channel& c, std::size_t k) {
    if (c.values) {
        return (*c.values)[k];
    }
    double v = 0.0;
    c.store->read(static_cast<std::size_t>(c.column), k, std::span<double>(&v, 1));
    return v * c.scale;
}

// The one modal dialog of opening a log, accepted after check(dialog) looked at it.
template <class Check> void acceptLogDialog(QTimer& poll, bool& seen, Check check) {
    QObject::connect(&poll, &QTimer::timeout, [&seen, check] {
        if (auto* dialog = qobject_cast<ui::LogOpenDialog*>(QApplication::activeModalWidget())) {
            seen = true;
            check(*dialog);
            dialog->accept();
        }
    });
    poll.start(20);
}

} // namespace

// Issue 13: File > Open of a PX4 ULog lists its topics, proposes sensor_combined and its six
// axes; accepted, the channels are the log's samples with rad/s shown as deg/s (the default) and
// the rate from the timestamps; the log's dropout is a gap the timing banner says.
void TestMainWindow::logOpensItsImuTopicInDegrees() {
    QSettings().remove(QStringLiteral("units/angularRateInDegrees"));
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("flight.ulg"));
    const auto samples = test::logwriters::makeSamples(2000, 250.0, 7);
    test::logwriters::ULogOptions options;
    options.dropout = true;
    test::logwriters::writeFile(path.toStdString(), test::logwriters::ulog(samples, options));

    ui::MainWindow window;
    window.show();
    QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
    QTimer poll;
    bool seen = false;
    ui::LogSelection proposed;
    acceptLogDialog(poll, seen, [&](const ui::LogOpenDialog& d) { proposed = d.selection(); });
    window.openFile(path); // a log goes to the topic picker, not the column mapping
    QVERIFY(opened.wait(10000));
    poll.stop();
    QVERIFY(seen);
    QCOMPARE(proposed.topic, std::string("sensor_combined"));
    QCOMPARE(proposed.columns, (std::vector<std::string>{"gx", "gy", "gz", "ax", "ay", "az"}));
    QVERIFY(proposed.angularRateInDegrees);

    const analysis::DataSet* data = window.dataSet();
    QVERIFY(data != nullptr);
    QCOMPARE(data->rows, samples.size());
    QCOMPARE(data->sampleRateHz, 250.0); // 4000 us between the timestamps
    QCOMPARE(data->channels.size(), std::size_t{6});
    constexpr double kDeg = 180.0 / 3.14159265358979323846;
    for (int i = 0; i < 3; ++i) {
        const analysis::Channel* g = data->channel(std::string("g") + "xyz"[i]);
        const analysis::Channel* a = data->channel(std::string("a") + "xyz"[i]);
        // In the log's store (one streaming pass), not in memory.
        QVERIFY(g != nullptr && a != nullptr && g->store && a->store && !g->values);
        QCOMPARE(g->unit, std::string("deg/s"));
        QCOMPARE(a->unit, std::string("m/s2"));
        QCOMPARE(g->sensor, noise::Sensor::Gyroscope);
        QCOMPARE(a->sensor, noise::Sensor::Accelerometer);
        for (const std::size_t k : {std::size_t{0}, std::size_t{999}, std::size_t{1999}}) {
            // sensor_combined holds float32 values.
            QCOMPARE(valueAt(*g, k),
                     static_cast<double>(static_cast<float>(samples[k].g[i])) * kDeg);
            QCOMPARE(valueAt(*a, k), static_cast<double>(static_cast<float>(samples[k].a[i])));
        }
    }
    const QString banner = window.timingBannerText();
    QVERIFY2(banner.contains(QStringLiteral("1 gap")), qPrintable(banner));
    QVERIFY(window.recentFiles().value(0).endsWith(QStringLiteral("flight.ulg")));
    // The fit's units follow the channel's: the gyro's N in deg/sqrt(h), as the table shows.
    ui::AllanView* view = window.allanView();
    QVERIFY(
        QTest::qWaitFor([&] { return !view->busy() && !view->result().channels.empty(); }, 20000));
    QCOMPARE(view->result().channels.at(0).name, std::string("gx"));
    QCOMPARE(view->result().channels.at(0).unit, std::string("deg/s"));
    const noise::TermUnits units = noise::termUnits(
        noise::Sensor::Gyroscope, noise::RateUnit::DegPerSecond, noise::NoiseTerm::N);
    const QString cell = view->termText(0, 2);
    QVERIFY2(cell.contains(ui::displayUnit(units.primary.unit)), qPrintable(cell));
}

// The same log read in rad/s, without the dialog (a given selection), and its timing panel: the
// log's figures, not recomputed from the repaired series.
void TestMainWindow::logInRadiansAndItsTimingPanel() {
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("imu.csv"));
    auto samples = test::logwriters::makeSamples(1000, 200.0, 3);
    samples.insert(samples.begin() + 500, samples[499]);         // a duplicated timestamp
    samples.erase(samples.begin() + 800, samples.begin() + 810); // 10 samples lost
    test::logwriters::writeText(path.toStdString(), test::logwriters::euroc(samples));
    QVERIFY(logs::isLogFile(path.toStdString()));

    ui::MainWindow window;
    window.show();
    QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
    ui::LogSelection selection;
    selection.topic = "csv";
    selection.columns = {"gx", "az"};
    selection.angularRateInDegrees = false;
    window.openLog(path, selection);
    QVERIFY(opened.wait(10000));
    const analysis::DataSet* data = window.dataSet();
    QCOMPARE(data->channels.size(), std::size_t{2});
    QCOMPARE(data->rows, std::size_t{990}); // the duplicate dropped
    QCOMPARE(data->sampleRateHz, 200.0);
    const analysis::Channel* gx = data->channel("gx");
    QVERIFY(gx != nullptr);
    QCOMPARE(gx->unit, std::string("rad/s"));
    QCOMPARE(gx->sensor, noise::Sensor::Gyroscope);
    // EuRoC writes %.17g: the values come back exactly.
    QCOMPARE(valueAt(*gx, 0), samples[0].g[0]);
    QCOMPARE(valueAt(*gx, 989), samples.back().g[0]);

    const QString banner = window.timingBannerText();
    QVERIFY2(banner.contains(QStringLiteral("1 gap")) &&
                 banner.contains(QStringLiteral("1 duplicated timestamp")),
             qPrintable(banner));
    // rad/s kept: the fit's N in rad/sqrt(h).
    ui::AllanView* view = window.allanView();
    QVERIFY(
        QTest::qWaitFor([&] { return !view->busy() && !view->result().channels.empty(); }, 20000));
    QCOMPARE(view->result().channels.at(0).unit, std::string("rad/s"));
    const noise::TermUnits units = noise::termUnits(
        noise::Sensor::Gyroscope, noise::RateUnit::RadPerSecond, noise::NoiseTerm::N);
    const QString cell = view->termText(0, 2);
    QVERIFY2(cell.contains(ui::displayUnit(units.primary.unit)), qPrintable(cell));

    QSignalSpy timing(&window, &ui::MainWindow::timingShown);
    QVERIFY(window.showTimingPanel());
    QCOMPARE(timing.count(), 1); // a log's figures are at hand
    const QString summary = timing.first().first().toString();
    QVERIFY2(summary.contains(QStringLiteral("Samples: 991")), qPrintable(summary)); // as read
    QVERIFY2(summary.contains(QStringLiteral("Duplicated timestamps: 1")), qPrintable(summary));
    QVERIFY2(summary.contains(QStringLiteral("Gaps (over 1.5 intervals): 1")), qPrintable(summary));
    QVERIFY2(summary.contains(QStringLiteral("Samples missing in gaps: 10")), qPrintable(summary));
}

// A log with no IMU topic says so in one line naming what it has, and shows no plot.
void TestMainWindow::logWithoutImuTopicSaysWhatItHas() {
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("weather.csv"));
    test::logwriters::writeText(path.toStdString(), "timestamp [ns],temperature,pressure\n"
                                                    "1000000000,20.5,1013\n2000000000,20.6,1012\n"
                                                    "3000000000,20.7,1011\n");
    ui::MainWindow window;
    window.show();
    QSignalSpy failed(&window, &ui::MainWindow::openFailed);
    window.openFile(path);
    QVERIFY(failed.wait(10000));
    const QString message = failed.first().first().toString();
    QVERIFY2(message.contains(QStringLiteral("no IMU topic")) &&
                 message.contains(QStringLiteral("it has: csv (")) && !message.contains('\n'),
             qPrintable(message));
    QVERIFY(window.dataSet() == nullptr);
}

// The timing of a board recording comes from its device clock t_us, measured when asked for.
void TestMainWindow::recordingTimingFromItsDeviceClock() {
    ui::MainWindow window;
    window.show();
    QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
    analysis::ColumnMapping mapping;
    window.openFile(kRecording, mapping);
    QVERIFY(opened.wait(10000));
    QVERIFY(window.timingBannerText().isEmpty());
    QSignalSpy timing(&window, &ui::MainWindow::timingShown);
    QVERIFY(window.showTimingPanel());
    QVERIFY(timing.count() == 1 || timing.wait(10000));
    const QString summary = timing.first().first().toString();
    QVERIFY2(summary.contains(QStringLiteral("Samples: 2000")), qPrintable(summary));
    QVERIFY2(summary.contains(QStringLiteral("Rate (from the median interval): 100 Hz")),
             qPrintable(summary));
}

namespace {

// Opens the handled recording (support/HandledRecording.h) with its six axes and waits for its
// Allan curves (and, when asked, for its motion search).
bool openHandled(ui::MainWindow& window, const QString& path) {
    QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
    analysis::ColumnMapping mapping;
    mapping.columns = {"gx", "gy", "gz", "ax", "ay", "az"};
    window.openFile(path, mapping);
    if (!opened.wait(10000)) {
        return false;
    }
    ui::AllanView* view = window.allanView();
    return QTest::qWaitFor([&] { return !view->busy() && !view->result().channels.empty(); },
                           20000);
}

// The OADEV (octave) of rows [first, end) of the data set's channel, computed here.
allan::DeviationResult sliceDeviation(const analysis::DataSet& data, const std::string& name,
                                      std::size_t first, std::size_t end) {
    const analysis::Channel* c = data.channel(name);
    analysis::AllanChannelInput input;
    input.samples = c->values;
    input.store = c->store;
    input.column = c->column;
    input.scale = c->scale;
    const auto slice = analysis::channelSamples(input, end - first, first);
    return allan::computeDeviation(*slice, allan::DataKind::Rate, data.tau0(),
                                   allan::parseAveragingGrid("octave"), {},
                                   allan::GridRange::Stable32);
}

// With IMUTESTER_SHOTS set (a folder), the window as it is now, for the docs; nothing otherwise.
void shootWindow(QWidget& window, const QString& name) {
    const QString folder = qEnvironmentVariable("IMUTESTER_SHOTS");
    if (!folder.isEmpty()) {
        QTest::qWait(300);
        window.grab().save(QStringLiteral("%1/%2.png").arg(folder, name));
    }
}

// A Shift+drag on the time series' plot from time `from` to `to` (seconds).
void shiftDrag(QCustomPlot* plot, double from, double to) {
    plot->replot();
    QCPAxis* time = plot->axisRects().front()->axis(QCPAxis::atBottom);
    const int y = plot->axisRects().front()->rect().center().y();
    const QPoint a(static_cast<int>(time->coordToPixel(from)), y);
    const QPoint b(static_cast<int>(time->coordToPixel(to)), y);
    QTest::mousePress(plot, Qt::LeftButton, Qt::ShiftModifier, a);
    QTest::mouseMove(plot, (a + b) / 2);
    QTest::mouseMove(plot, b);
    QTest::mouseRelease(plot, Qt::LeftButton, Qt::ShiftModifier, b);
}

} // namespace

// Issue 26 item 0: a range dragged on the time series is what the Allan plot shows (the slice's
// deviation, bit for bit), and it comes back when the file is opened again.
void TestMainWindow::draggedRangeIsAnalysedAndKept() {
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("handled.csv"));
    {
        QFile f(path);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(test::handledCsv());
    }
    std::pair<std::size_t, std::size_t> rows;
    {
        ui::MainWindow window;
        window.resize(1400, 900);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        QVERIFY(openHandled(window, path));
        ui::AllanView* view = window.allanView();
        const std::size_t wholeSamples = view->result().channels.at(0).deviation.samples;
        QCOMPARE(wholeSamples, std::size_t{3000});
        shiftDrag(window.timeSeriesView()->plot(), 8.0, 25.0);
        QVERIFY(window.rangeSelection()->range().has_value());
        rows = view->rowRange();
        // Within a pixel of the drag's ends (the plot is about 700 pixels for 30 s).
        QVERIFY2(rows.first >= 780 && rows.first <= 820, qPrintable(QString::number(rows.first)));
        QVERIFY2(rows.second >= 2480 && rows.second <= 2520,
                 qPrintable(QString::number(rows.second)));
        QVERIFY(QTest::qWaitFor(
            [&] { return !view->busy() && view->result().settings.firstRow == rows.first; },
            20000));
        const allan::DeviationResult direct =
            sliceDeviation(*window.dataSet(), "gx", rows.first, rows.second);
        const analysis::AllanChannelResult& gx = view->result().channels.at(0);
        QCOMPARE(gx.name, std::string("gx"));
        QCOMPARE(gx.deviation.samples, rows.second - rows.first);
        QCPGraph* graph = view->curve(QStringLiteral("gx"));
        QVERIFY(graph != nullptr);
        QCOMPARE(graph->dataCount(), static_cast<int>(direct.points.size()));
        for (std::size_t i = 0; i < direct.points.size(); ++i) {
            QCOMPARE(graph->dataMainValue(static_cast<int>(i)), direct.points[i].dev);
        }
        QVERIFY(window.rangeSelection()->rangeBanner()->isVisible());
        const QString said = window.rangeSelection()->rangeBanner()->text();
        QVERIFY2(
            said.startsWith(QStringLiteral("Analysed: ")) &&
                said.contains(
                    QStringLiteral("(rows %1 to %2 of 3000)").arg(rows.first).arg(rows.second)),
            qPrintable(said));
    }
    // Opened again: the same rows analysed.
    ui::MainWindow again;
    again.show();
    QVERIFY(openHandled(again, path));
    QCOMPARE(again.allanView()->rowRange(), rows);
    QVERIFY(QTest::qWaitFor(
        [&] {
            return !again.allanView()->busy() &&
                   again.allanView()->result().settings.firstRow == rows.first;
        },
        20000));
    QCOMPARE(again.allanView()->result().channels.at(0).deviation.samples,
             rows.second - rows.first);
    // Whole Recording: every row again, and forgotten for the file.
    again.rangeSelection()->resetRange();
    QCOMPARE(again.allanView()->rowRange(), (std::pair<std::size_t, std::size_t>{0, 0}));
    QVERIFY(!QSettings().allKeys().join(' ').contains(QStringLiteral("handled.csv")));
}

// Issue 26 item 0: the handled recording's motion is found (2 to 6 s), shaded, and the banner's
// button analyses the longest still segment (6 s to the end).
void TestMainWindow::motionBannerSelectsTheLongestStillSegment() {
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("moved.csv"));
    {
        QFile f(path);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(test::handledCsv());
    }
    ui::MainWindow window;
    window.resize(1400, 900);
    window.show();
    ui::RangeSelection* range = window.rangeSelection();
    QSignalSpy found(range, &ui::RangeSelection::motionFound);
    QVERIFY(openHandled(window, path));
    QVERIFY(found.count() > 0 || found.wait(10000));
    QVERIFY(range->motion().has_value());
    QCOMPARE(range->motion()->moving.size(), std::size_t{1});
    ui::Banner* banner = range->motionBanner();
    QVERIFY(banner->isVisible());
    QVERIFY2(banner->text().startsWith(QStringLiteral("The sensor moves in 1 segment (14.0 % of "
                                                      "30.0 s: 1.9-6.1 s)")),
             qPrintable(banner->text()));
    QAbstractButton* still = nullptr;
    for (QAbstractButton* b : banner->findChildren<QAbstractButton*>()) {
        if (b->text() == QStringLiteral("Analyse Longest Still Segment")) {
            still = b;
        }
    }
    QVERIFY(still != nullptr);
    shootWindow(window, QStringLiteral("motion-banner"));
    still->click();
    const auto rows = window.allanView()->rowRange();
    QVERIFY2(rows.first >= 600 && rows.first <= 620, qPrintable(QString::number(rows.first)));
    QCOMPARE(rows.second, std::size_t{0}); // to the end
    QVERIFY(QTest::qWaitFor(
        [&] {
            return !window.allanView()->busy() &&
                   window.allanView()->result().settings.firstRow == rows.first;
        },
        20000));
    const allan::DeviationResult direct = sliceDeviation(*window.dataSet(), "gx", rows.first, 3000);
    QCOMPARE(window.allanView()->result().channels.at(0).deviation.points.at(0).dev,
             direct.points.at(0).dev);
    shootWindow(window, QStringLiteral("motion-still-segment"));
    window.rangeSelection()->resetRange();
}

namespace {

// The in-process board of the live tests: 200 Hz, 20 times faster than real time.
constexpr double kLivePollHz = 200.0;
constexpr double kLiveSpeed = 20.0;

// A window for the live motion tests: shown, recording into folder, its live search every
// 150 ms over spans of 4 s.
ui::LiveMotion& showForLiveMotion(ui::MainWindow& window, const QString& folder) {
    window.setRecordingFolder(folder);
    window.resize(1400, 900);
    window.show();
    ui::LiveMotion& motion = *window.liveMotion();
    motion.setSearchInterval(150);
    motion.setSearchSpan(4.0);
    return motion;
}

// Connects the window to the simulated board of config and waits for its first rows; returns
// the device time of the first row recorded (seconds), negative on failure.
double connectSimulated(ui::MainWindow& window, const sim::BoardConfig& config) {
    window.setSimulatorConfig(config, kLiveSpeed);
    window.connectToPort(QString::fromLatin1(serial::kSimulatedPortName), 115200);
    std::shared_ptr<const store::SampleStore> store;
    if (!QTest::qWaitFor(
            [&] {
                store = window.session() ? window.session()->history() : nullptr;
                return store && store->rows() > 0;
            },
            10000)) {
        return -1.0;
    }
    double t = 0.0;
    store->read(static_cast<std::size_t>(store->columnIndex("t_us")), 0, std::span<double>(&t, 1));
    return t * 1e-6;
}

// Waits until a search of the live motion has covered the device time up to untilS.
bool searchedUntil(const ui::LiveMotion& motion, double firstRowS, double untilS) {
    return QTest::qWaitFor([&] { return firstRowS + motion.motion().durationS >= untilS; }, 15000);
}

} // namespace

// Issue 26 item 0, live: the window's own board, handled twice while it streams, is found
// moving: the segments within 0.5 s of the true turns (in the recording's seconds and on the
// time series' axis), the banner says them; the first turn stays shaded once it has left the
// rows each search reads (a 4 s span here). Connecting to another board clears them. About
// 1 s (12 s of device time at 20x).
void TestMainWindow::liveBoardHandledIsFoundMoving() {
    QTemporaryDir dir;
    ui::MainWindow window;
    ui::LiveMotion& motion = showForLiveMotion(window, dir.path());
    sim::BoardConfig config;
    config.pollHz = kLivePollHz;
    config.seed = 26;
    const std::vector<analysis::TimeSegment> turns{{3.0, 4.5}, {7.5, 8.5}};
    config.handling = {{turns[0].startS, turns[0].seconds(), sim::Pose{10.0, 35.0, 30.0}},
                       {turns[1].startS, turns[1].seconds(), sim::Pose{10.0, -20.0, 30.0}}};
    const double first = connectSimulated(window, config);
    QVERIFY(first >= 0.0 && first < turns[0].startS - 1.0);
    QVERIFY(searchedUntil(motion, first, 12.0));
    const analysis::MotionReport& found = motion.motion();
    QVERIFY(found.examined);
    QCOMPARE(found.moving.size(), turns.size());
    const std::size_t rects =
        static_cast<std::size_t>(window.timeSeriesView()->plot()->axisRects().size());
    const std::vector<std::pair<double, double>> shaded = motion.shadedSpans();
    QCOMPARE(shaded.size(), turns.size() * rects);
    for (std::size_t i = 0; i < turns.size(); ++i) {
        const double start = turns[i].startS - first;
        const double end = turns[i].endS - first;
        const analysis::TimeSegment& m = found.moving[i];
        const auto [from, to] = shaded[i * rects];
        const QString said = QStringLiteral("turn %1: found %2-%3 s, shaded %4-%5 s, true %6-%7 s")
                                 .arg(i)
                                 .arg(m.startS)
                                 .arg(m.endS)
                                 .arg(from)
                                 .arg(to)
                                 .arg(start)
                                 .arg(end);
        qInfo("%s", qPrintable(said));
        QVERIFY2(std::abs(m.startS - start) <= 0.5 && std::abs(m.endS - end) <= 0.5,
                 qPrintable(said));
        QVERIFY2(std::abs(from - start) <= 0.5 && std::abs(to - end) <= 0.5, qPrintable(said));
    }
    ui::Banner* banner = motion.banner();
    QVERIFY(banner->isVisible());
    QVERIFY2(banner->text().startsWith(QStringLiteral("The sensor moves in 2 segments (")),
             qPrintable(banner->text()));
    shootWindow(window, QStringLiteral("live-motion"));
    // Another board (still): nothing of the first one stays, and nothing is found on it.
    config.handling.clear();
    config.seed = 27;
    const double second = connectSimulated(window, config);
    QVERIFY(second >= 0.0);
    QVERIFY(motion.motion().moving.empty());
    QVERIFY(motion.shadedSpans().empty());
    QVERIFY(!banner->isVisible());
    QVERIFY(searchedUntil(motion, second, second + 5.0));
    QVERIFY(motion.motion().moving.empty());
    QVERIFY(!banner->isVisible());
    window.disconnectFromPort();
}

// Issue 26 item 0, live: a still board streaming for 10 s of device time (many searches) shows
// no motion banner and no shading. About 0.6 s.
void TestMainWindow::liveStillBoardShowsNoMotion() {
    QTemporaryDir dir;
    ui::MainWindow window;
    ui::LiveMotion& motion = showForLiveMotion(window, dir.path());
    sim::BoardConfig config;
    config.pollHz = kLivePollHz;
    config.seed = 31;
    const double first = connectSimulated(window, config);
    QVERIFY(first >= 0.0);
    QVERIFY(searchedUntil(motion, first, 10.0));
    QVERIFY(motion.searches() >= 3);
    QVERIFY(motion.motion().examined);
    QVERIFY2(motion.motion().moving.empty(),
             qPrintable(QString::fromStdString(motion.motion().summary())));
    QVERIFY(motion.shadedSpans().empty());
    QVERIFY(!motion.banner()->isVisible());
    window.disconnectFromPort();
}

QTEST_MAIN(TestMainWindow)
#include "tst_main_window.moc"
