// End-to-end acceptance of issue #7: `imutester-cli procedure` against `imutester-sim` with its
// HMC5883L refreshing at 15 Hz, f1 = 15 Hz, 3 steps, 6 poses, at 20 times real time.
#include <QDir>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QTest>

#include <cmath>
#include <memory>

namespace {
const QString kBin = QStringLiteral(IMUTESTER_BIN_DIR);
}

class TestProcedureCli : public QObject {
    Q_OBJECT
private slots:
    void init() {
        dir_ = std::make_unique<QTemporaryDir>();
        QVERIFY(dir_->isValid());
    }
    void cleanup() { dir_.reset(); }

    void rotationTestOnTheSimulatedBoard();
    void badOptionsAreOneLineErrors_data();
    void badOptionsAreOneLineErrors();

private:
    QString path(const QString& name) const { return dir_->filePath(name); }
    std::unique_ptr<QTemporaryDir> dir_;
};

void TestProcedureCli::rotationTestOnTheSimulatedBoard() {
    QProcess sim;
    sim.setProgram(kBin + "/imutester-sim");
    sim.setArguments({"--link", path("board"), "--mag-odr", "15", "--speed", "50", "--seed", "7"});
    sim.start();
    QVERIFY(sim.waitForStarted());
    QVERIFY(sim.waitForReadyRead(10000));
    QVERIFY(sim.readLine().startsWith("/dev/pts/"));

    QProcess cli;
    cli.setProgram(kBin + "/imutester-cli");
    cli.setArguments({"procedure", "--port", path("board"), "--f1", "15", "--steps", "3", "--poses",
                      "6", "--output", path("report"), "--format", "json"});
    QElapsedTimer wall;
    wall.start();
    cli.start();
    QVERIFY(cli.waitForStarted());
    const bool done = cli.waitForFinished(360000);
    const double seconds = static_cast<double>(wall.elapsed()) / 1000.0;
    sim.terminate();
    sim.waitForFinished(5000);
    if (!done) {
        cli.kill();
        cli.waitForFinished();
        QFAIL("imutester-cli procedure did not finish within 360 s");
    }
    const QString err = QString::fromLocal8Bit(cli.readAllStandardError());
    QVERIFY2(cli.exitCode() == 0, qPrintable(err));
    qInfo("headless procedure: %.1f s wall", seconds);
    const QJsonObject json = QJsonDocument::fromJson(cli.readAllStandardOutput()).object();

    const QJsonArray f = json["frequencies"].toArray();
    QCOMPARE(f.size(), 3);
    QCOMPARE(f[0].toDouble(), 15.0);
    QCOMPARE(f[1].toDouble(), 30.0);
    QCOMPARE(f[2].toDouble(), 45.0);
    // Rows 2 and 3 oversampled (polled 2 and 3 times per refresh) and not applicable, row 1
    // applicable.
    const QJsonArray applicable = json["applicable"].toArray();
    const QJsonArray oversampled = json["oversampled"].toArray();
    const QJsonArray ratio = json["refresh_ratio"].toArray();
    for (int i = 0; i < 3; ++i) {
        QCOMPARE(applicable[i].toBool(), i == 0);
        QCOMPARE(oversampled[i].toBool(), i != 0);
        QVERIFY(std::abs(ratio[i].toDouble() - (i + 1.0)) < 0.05 * (i + 1.0));
    }
    QCOMPARE(json["best"].toObject()["row"].toInt(), 0);
    // Results: 3 rows of 8 factors and the maximum.
    const QJsonArray results = json["results"].toArray();
    QCOMPARE(results.size(), 3);
    QCOMPARE(results[0].toArray().size(), 9);
    // The direct check: within the interval for row 1 only; at m = 1 the held rows spread
    // sqrt(R) times more than their Allan deviation predicts (docs/procedure.md).
    const QJsonArray consistent = json["prediction_consistent"].toArray();
    const QJsonArray prediction = json["prediction_ratio"].toArray();
    const QJsonArray interval = json["prediction_interval"].toArray();
    for (int i = 0; i < 3; ++i) {
        QCOMPARE(consistent[i].toBool(), i == 0);
        const double r1 = prediction[i].toArray()[0].toDouble();
        QVERIFY2(std::abs(r1 / std::sqrt(i + 1.0) - 1.0) < 0.06, qPrintable(QString::number(r1)));
        const QJsonArray cells = interval[i].toArray();
        bool all = true;
        for (int j = 0; j < cells.size(); ++j) {
            const QJsonArray lh = cells[j].toArray();
            all = all && lh[0].toDouble() <= 1.0 && 1.0 <= lh[1].toDouble();
        }
        QCOMPARE(all, i == 0);
    }
    // The report folder: the raw session, one recording per step and pose, the matrices.
    QDir report(path("report"));
    for (const char* name :
         {"session.csv", "allan_x.csv", "allan_y.csv", "allan_z.csv", "results.csv",
          "prediction_ratio.csv", "prediction_interval.csv", "verdicts.csv", "report.json"}) {
        QVERIFY2(QFileInfo(report.filePath(name)).size() > 0, name);
    }
    QCOMPARE(QDir(report.filePath("recordings")).entryList({"*.csv"}).size(), 3 + 6 * 3);
}

void TestProcedureCli::badOptionsAreOneLineErrors_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<int>("exitCode");
    QTest::addColumn<QString>("message");
    const QString out = QDir::temp().filePath("imutester-procedure-never-written");
    QTest::addRow("few points") << QStringList{"--port",   "/dev/null", "--f1",     "15",
                                               "--points", "1000",      "--output", out}
                                << 2 << "--points: 1000 is outside 16000..";
    QTest::addRow("no f1") << QStringList{"--port", "/dev/null", "--output", out} << 2
                           << "--f1 is required";
    QTest::addRow("bad dm") << QStringList{"--port", "/dev/null", "--f1",     "15",
                                           "--dm",   "0",         "--output", out}
                            << 2 << "--dm: 0 is outside";
    QTest::addRow("short poses") << QStringList{"--port", "/dev/null", "--f1",     "15",
                                                "--dm",   "100",       "--output", out}
                                 << 2 << "--pose-points: 300 points give fewer than two";
    QTest::addRow("missing port") << QStringList{"--port",   "/nonexistent/ttyIMU",
                                                 "--f1",     "15",
                                                 "--output", QString()}
                                  << 1 << "/nonexistent/ttyIMU";
}

void TestProcedureCli::badOptionsAreOneLineErrors() {
    QFETCH(QStringList, args);
    QFETCH(int, exitCode);
    QFETCH(QString, message);
    const int last = static_cast<int>(args.size()) - 1;
    if (args[last].isEmpty()) {
        args[last] = path("report");
    }
    QProcess cli;
    cli.setProgram(kBin + "/imutester-cli");
    cli.setArguments(QStringList{"procedure", "--give-up", "1"} + args);
    cli.start();
    QVERIFY(cli.waitForFinished(30000));
    const QString err = QString::fromLocal8Bit(cli.readAllStandardError()).trimmed();
    QCOMPARE(cli.exitCode(), exitCode);
    QVERIFY2(err.contains(message), qPrintable(err));
    QCOMPARE(err.count('\n'), 0);
}

QTEST_GUILESS_MAIN(TestProcedureCli)
#include "tst_procedurecli.moc"
