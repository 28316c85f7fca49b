// BatchReport (issue 25): the batch's verdict, median and spread with the odd unit out, and the
// summaries a test rig reads.
#include "judge/BatchReport.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTest>

using namespace imutester;
using judge::Verdict;

namespace {

judge::UnitReport unit(const std::string& name, double n, Verdict v) {
    judge::UnitReport u;
    u.unit = name;
    u.file = name + ".csv";
    judge::AxisVerdict a;
    a.channel = "gx";
    judge::TermVerdict t;
    t.key = "N";
    t.unit = "deg/s/sqrt(Hz)";
    t.value = n;
    t.limit = 0.03;
    t.verdict = v;
    t.neededSeconds = v == Verdict::Undecided ? 600.0 : 0.0;
    a.verdict = v;
    a.neededSeconds = t.neededSeconds;
    a.terms.push_back(t);
    u.axes.push_back(a);
    judge::settleUnit(u);
    return u;
}

judge::BatchReport batch() {
    judge::BatchReport b;
    b.spec.name = "L3G4200D";
    b.units = {unit("u1", 0.020, Verdict::Pass), unit("u2", 0.022, Verdict::Pass),
               unit("u3", 0.018, Verdict::Pass), unit("u4", 0.021, Verdict::Pass),
               unit("u5", 0.060, Verdict::Fail)};
    return b;
}

} // namespace

class TestBatchReport : public QObject {
    Q_OBJECT
private slots:
    void verdicts() {
        judge::BatchReport b = batch();
        QCOMPARE(b.verdict(), Verdict::Fail);
        b.units.back() = unit("u5", 0.0301, Verdict::Undecided);
        QCOMPARE(b.verdict(), Verdict::Undecided);
        QCOMPARE(b.units.back().neededSeconds, 600.0);
        b.units.pop_back();
        QCOMPARE(b.verdict(), Verdict::Pass);
        QCOMPARE(judge::BatchReport{}.verdict(), Verdict::Undecided); // nothing judged
    }

    void medianSpreadAndTheOddOneOut() {
        // Values 0.018, 0.020, 0.021, 0.022, 0.060: median 0.021; absolute deviations 0.003,
        // 0.001, 0, 0.001, 0.039, their median 0.001, so the spread is 1.4826e-3 and u5 lies
        // 0.039 / 1.4826e-3 = 26.3 spreads away.
        const std::vector<judge::TermSpread> s = judge::batchSpread(batch());
        QCOMPARE(s.size(), std::size_t{1});
        QCOMPARE(s[0].units, std::size_t{5});
        QVERIFY(std::abs(s[0].median - 0.021) < 1e-15);
        QVERIFY(std::abs(s[0].spread - 1.4826e-3) < 1e-12);
        QCOMPARE(s[0].outlier, std::string("u5"));
        QVERIFY(std::abs(s[0].outlierDistance - 0.039 / 1.4826e-3) < 1e-9);
    }

    void summaries() {
        judge::BatchReport b = batch();
        b.skipped.push_back({"notes.txt", "notes.txt:1: no numeric data rows after the header"});
        const QJsonObject j =
            QJsonDocument::fromJson(QByteArray::fromStdString(judge::summaryJson(b))).object();
        QCOMPARE(j["verdict"].toString(), QString("fail"));
        const QJsonArray units = j["units"].toArray();
        QCOMPARE(units.size(), 5);
        QCOMPARE(units[4]["unit"].toString(), QString("u5"));
        QCOMPARE(units[4]["verdict"].toString(), QString("fail"));
        const QJsonObject n = units[4]["axes"][0]["terms"][0].toObject();
        QCOMPARE(n["value"].toDouble(), 0.060);
        QCOMPARE(n["limit"].toDouble(), 0.03);
        QCOMPARE(n["verdict"].toString(), QString("fail"));
        QCOMPARE(j["spread"][0]["outlier"].toString(), QString("u5"));
        QCOMPARE(j["skipped"][0]["file"].toString(), QString("notes.txt"));
        const QString csv = QString::fromStdString(judge::summaryCsv(b));
        QCOMPARE(csv.count('\n'), 1 + 5 + 1);
        QVERIFY(csv.contains("\nu5,u5.csv,fail,gx,N,0.06,"));
        QVERIFY(csv.contains("\n,notes.txt,skipped,"));
    }

    void durations() {
        QCOMPARE(judge::formatDuration(90.0), std::string("90 s"));
        QCOMPARE(judge::formatDuration(546.9), std::string("9.1 min"));
        QCOMPARE(judge::formatDuration(28800.0), std::string("8.0 h"));
        QCOMPARE(judge::formatDuration(std::numeric_limits<double>::infinity()),
                 std::string("unbounded"));
    }
};

QTEST_APPLESS_MAIN(TestBatchReport)
#include "tst_batch_report.moc"
