// imutester-cli adev --column a,b,c: one parse, and per column the same numbers as one call per
// column (CSV and JSON); its errors name the column.
#include "support/CliRun.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QtTest>

#include <random>

namespace {

using imutester::test::CliRun;
using imutester::test::runCli;

} // namespace

class TestAdevColumns : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void csvEqualsOneCallPerColumn_data();
    void csvEqualsOneCallPerColumn();
    void jsonEqualsOneCallPerColumn();
    void badColumnInTheList();

private:
    QTemporaryDir dir_;
    QString file_;
};

void TestAdevColumns::initTestCase() {
    QVERIFY(dir_.isValid());
    // A recording (raw counts, a gap line) of 3000 rows at 100 Hz.
    std::mt19937 random(5);
    std::normal_distribution<double> noise(0.0, 30.0);
    QByteArray text = "# format: imutester-recording 1\n# rate_hz: 100\n"
                      "seq,t_us,ax,ay,az,gx,gy,gz,mx,my,mz\n";
    for (int i = 0; i < 3000; ++i) {
        if (i == 1234) {
            text += "# gap: 1 sample missing\n";
        }
        text += QByteArray::number(i) + ',' + QByteArray::number(i * 10000);
        for (int k = 0; k < 9; ++k) {
            text += ',' + QByteArray::number(static_cast<int>(noise(random)) + k * 100);
        }
        text += '\n';
    }
    file_ = dir_.filePath(QStringLiteral("rec.csv"));
    QFile f(file_);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write(text);
}

void TestAdevColumns::csvEqualsOneCallPerColumn_data() {
    QTest::addColumn<QString>("columns");
    QTest::addColumn<QString>("threads");
    QTest::newRow("nine, all cores") << "ax,ay,az,gx,gy,gz,mx,my,mz"
                                     << "0";
    QTest::newRow("nine, one thread") << "ax,ay,az,gx,gy,gz,mx,my,mz"
                                      << "1";
    QTest::newRow("by number, repeated") << "6,3,gx"
                                         << "2";
}

void TestAdevColumns::csvEqualsOneCallPerColumn() {
    QFETCH(QString, columns);
    QFETCH(QString, threads);
    const CliRun all =
        runCli({"adev", file_, "--column", columns, "--threads", threads, "--stat", "adev"});
    QCOMPARE(all.status, 0);
    QByteArray expected = "column,tau,m,n,dev,dev_low,dev_high,edf,alpha\n";
    for (const QString& c : columns.split(',')) {
        const CliRun one = runCli({"adev", file_, "--column", c, "--stat", "adev"});
        QCOMPARE(one.status, 0);
        const QList<QByteArray> lines = one.out.split('\n');
        QVERIFY(lines.size() > 3);
        QCOMPARE(lines[0], QByteArray("tau,m,n,dev,dev_low,dev_high,edf,alpha"));
        // The name as the file's header row gives it.
        const QByteArray name = c == "6" ? "gx" : c == "3" ? "ax" : c.toLatin1();
        for (int i = 1; i < lines.size(); ++i) {
            if (!lines[i].isEmpty()) {
                expected += name + ',' + lines[i] + '\n';
            }
        }
    }
    QCOMPARE(all.out, expected);
}

void TestAdevColumns::jsonEqualsOneCallPerColumn() {
    const CliRun all = runCli({"adev", file_, "--column", "gz,mx", "--format", "json"});
    QCOMPARE(all.status, 0);
    const QJsonArray results = QJsonDocument::fromJson(all.out).object()["columns"].toArray();
    QCOMPARE(results.size(), 2);
    const QStringList names = {"gz", "mx"};
    for (int c = 0; c < 2; ++c) {
        const CliRun one = runCli({"adev", file_, "--column", names[c], "--format", "json"});
        QCOMPARE(one.status, 0);
        QJsonObject expected = QJsonDocument::fromJson(one.out).object();
        QVERIFY(expected["points"].toArray().size() > 5);
        QCOMPARE(expected["samples"].toInt(), 3000);
        expected.insert("column", names[c]);
        QCOMPARE(results[c].toObject(), expected);
    }
}

void TestAdevColumns::badColumnInTheList() {
    const CliRun r = runCli({"adev", file_, "--column", "gx,gq"});
    QCOMPARE(r.status, 2);
    QVERIFY2(r.err.contains("no column named 'gq' (columns: seq, t_us, ax"), r.err.constData());
    QCOMPARE(r.err.count('\n'), 1);
    QVERIFY(r.out.isEmpty());
}

QTEST_GUILESS_MAIN(TestAdevColumns)
#include "tst_adev_columns.moc"
