// Export from the real window: every image format, the Allan table, the time series.
#include "AllanView.h"
#include "MainWindow.h"
#include "PlotExporter.h"
#include "TimeSeriesView.h"

#include <QDir>
#include <QFile>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSvgRenderer>
#include <QTemporaryDir>
#include <QTest>
#include <QToolButton>
#include <QXmlStreamReader>

using namespace imutester;

class TestExport : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void images_data();
    void images();
    void allanTable();
    void timeSeries();
    void longTimeSeriesInSlices();

private:
    std::unique_ptr<ui::MainWindow> window_;
    QTemporaryDir dir_;
};

void TestExport::initTestCase() {
    QStandardPaths::setTestModeEnabled(true);
    QVERIFY(dir_.isValid());
    window_ = std::make_unique<ui::MainWindow>();
    window_->show();
    QSignalSpy opened(window_.get(), &ui::MainWindow::fileOpened);
    analysis::ColumnMapping mapping;
    mapping.columns = {"gx", "gy", "gz", "mx", "my", "mz"};
    mapping.sampleRateHz = 100.0;
    mapping.physicalUnits = false;
    window_->openFile(QStringLiteral(IMUTESTER_TEST_DATA "/ui/white_noise_100hz.csv"), mapping);
    QVERIFY(opened.wait(10000));
    ui::AllanView* view = window_->allanView();
    QVERIFY(QTest::qWaitFor([&] { return !view->busy() && view->result().channels.size() == 6; },
                            20000));
}

void TestExport::images_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<int>("target");
    QTest::addColumn<int>("width");
    QTest::addColumn<int>("height");
    QTest::addColumn<double>("dpi");
    using T = ui::ImageExportDialog::Target;
    QTest::newRow("png allan") << "allan.png" << int(T::AllanPlot) << 1200 << 800 << 150.0;
    QTest::newRow("jpg series") << "series.jpg" << int(T::TimeSeries) << 640 << 480 << 96.0;
    QTest::newRow("png whole") << "whole.png" << int(T::WholeView) << 1920 << 1080 << 96.0;
    QTest::newRow("pdf allan") << "allan.pdf" << int(T::AllanPlot) << 1200 << 800 << 300.0;
    QTest::newRow("pdf whole") << "whole.pdf" << int(T::WholeView) << 1600 << 900 << 96.0;
    QTest::newRow("svg allan") << "allan.svg" << int(T::AllanPlot) << 1000 << 700 << 96.0;
    QTest::newRow("svg whole") << "whole.svg" << int(T::WholeView) << 1600 << 900 << 96.0;
}

void TestExport::images() {
    QFETCH(QString, file);
    QFETCH(int, target);
    QFETCH(int, width);
    QFETCH(int, height);
    QFETCH(double, dpi);
    const QString path = dir_.filePath(file);
    QCOMPARE(window_->exportImage(path, static_cast<ui::ImageExportDialog::Target>(target),
                                  QSize(width, height), dpi),
             QString());
    QFile f(path);
    QVERIFY(f.open(QIODevice::ReadOnly));
    const QByteArray bytes = f.readAll();
    QVERIFY(bytes.size() > 1000);
    if (file.endsWith(QLatin1String(".png")) || file.endsWith(QLatin1String(".jpg"))) {
        QImage image;
        QVERIFY(image.load(path));
        QCOMPARE(image.width(), width);
        QCOMPARE(image.height(), height);
        QCOMPARE(qRound(image.dotsPerMeterX() * 0.0254), qRound(dpi));
        // Not a blank picture: the curves put many colours on it.
        QSet<QRgb> colours;
        for (int y = 0; y < height; y += 7) {
            for (int x = 0; x < width; x += 7) {
                colours.insert(image.pixel(x, y));
            }
        }
        QVERIFY(colours.size() > 8);
    } else if (file.endsWith(QLatin1String(".pdf"))) {
        QVERIFY(bytes.startsWith("%PDF-1."));
        QVERIFY(bytes.trimmed().endsWith("%%EOF"));
        QVERIFY(bytes.contains("/MediaBox"));
    } else {
        QXmlStreamReader xml(bytes);
        bool sawSvg = false;
        int paths = 0;
        while (!xml.atEnd()) {
            if (xml.readNext() == QXmlStreamReader::StartElement) {
                sawSvg = sawSvg || xml.name() == QLatin1String("svg");
                paths +=
                    xml.name() == QLatin1String("path") || xml.name() == QLatin1String("polyline");
            }
        }
        QVERIFY2(!xml.hasError(), qPrintable(xml.errorString()));
        QVERIFY(sawSvg);
        QVERIFY(paths > 10);
        QSvgRenderer renderer(path);
        QVERIFY(renderer.isValid());
        QCOMPARE(renderer.viewBox(), QRect(0, 0, width, height));
    }
}

void TestExport::allanTable() {
    const analysis::AllanJobResult& result = window_->allanView()->result();
    const QString json = dir_.filePath(QStringLiteral("allan.json"));
    const QString csv = dir_.filePath(QStringLiteral("allan.csv"));
    QCOMPARE(ui::PlotExporter::exportAllanTable(result, json), QString());
    QCOMPARE(ui::PlotExporter::exportAllanTable(result, csv), QString());

    QFile jf(json);
    QVERIFY(jf.open(QIODevice::ReadOnly));
    QJsonParseError error;
    const QJsonDocument doc = QJsonDocument::fromJson(jf.readAll(), &error);
    QCOMPARE(error.error, QJsonParseError::NoError);
    QCOMPARE(doc.object().value(QStringLiteral("stat")).toString(), QStringLiteral("oadev"));
    const QJsonArray channels = doc.object().value(QStringLiteral("channels")).toArray();
    QCOMPARE(channels.size(), 6);
    std::size_t points = 0;
    for (int c = 0; c < channels.size(); ++c) {
        const QJsonArray pts = channels[c].toObject().value(QStringLiteral("points")).toArray();
        const auto& expected = result.channels[static_cast<std::size_t>(c)].deviation.points;
        QCOMPARE(static_cast<std::size_t>(pts.size()), expected.size());
        QCOMPARE(pts[0].toObject().value(QStringLiteral("dev")).toDouble(), expected[0].dev);
        points += expected.size();
    }

    QFile cf(csv);
    QVERIFY(cf.open(QIODevice::ReadOnly | QIODevice::Text));
    const QStringList lines = QString::fromUtf8(cf.readAll()).split('\n', Qt::SkipEmptyParts);
    QCOMPARE(static_cast<std::size_t>(lines.size()), points + 2); // comment and header rows
    QVERIFY(lines[1].startsWith(QStringLiteral("channel,unit,tau,m,n,dev")));
    const QStringList first = lines[2].split(',');
    QCOMPARE(first[0], QStringLiteral("gx"));
    QCOMPARE(first[5].toDouble(), result.channels[0].deviation.points[0].dev);
}

void TestExport::timeSeries() {
    const ui::TimeSeriesBuffer& buffer = window_->timeSeriesBuffer();
    QCOMPARE(buffer.size(), std::size_t{2000});
    const QString all = dir_.filePath(QStringLiteral("all.csv"));
    QCOMPARE(ui::PlotExporter::exportTimeSeries(buffer, all, false, std::nullopt), QString());
    QFile f(all);
    QVERIFY(f.open(QIODevice::ReadOnly | QIODevice::Text));
    const QStringList lines = QString::fromUtf8(f.readAll()).split('\n', Qt::SkipEmptyParts);
    QCOMPARE(lines.size(), 2002);
    QVERIFY2(lines[0].startsWith(QStringLiteral("# units: s, ")), qPrintable(lines[0])); // #15
    QCOMPARE(lines[1], QStringLiteral("t_s,gx,gy,gz,mx,my,mz,|B|"));
    QCOMPARE(lines[2].split(',')[1].toDouble(), 5.0); // gx of the first row, counts as in file

    const QString part = dir_.filePath(QStringLiteral("part.csv"));
    QCOMPARE(ui::PlotExporter::exportTimeSeries(buffer, part, false, std::pair{2.0, 2.995}),
             QString());
    QFile g(part);
    QVERIFY(g.open(QIODevice::ReadOnly | QIODevice::Text));
    const QStringList rows = QString::fromUtf8(g.readAll()).split('\n', Qt::SkipEmptyParts);
    QCOMPARE(rows.size(), 102); // the units, the names, t = 2.00 .. 2.99 at 100 Hz
    QCOMPARE(rows[2].split(',')[0].toDouble(), 2.0);
}

// Issue 12: a long series is exported in slices (the window stays usable, 1 MiB of text at a
// time, not the whole file in memory), with Cancel; the file appears only once complete.
void TestExport::longTimeSeriesInSlices() {
    const QString source = dir_.filePath(QStringLiteral("long.csv"));
    constexpr int kRows = 300000;
    {
        QFile f(source);
        QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Text));
        QByteArray text = "# rate_hz: 1000\nt_s,gx\n";
        for (int i = 0; i < kRows; ++i) {
            text +=
                QByteArray::number(i * 1e-3, 'g', 10) + ',' + QByteArray::number(i % 977) + '\n';
        }
        f.write(text);
    }
    ui::MainWindow window;
    window.show();
    QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
    analysis::ColumnMapping mapping;
    mapping.columns = {"gx"};
    mapping.sampleRateHz = 0.0; // the header's
    window.openFile(source, mapping);
    QVERIFY(opened.wait(20000));
    QCOMPARE(window.timeSeriesBuffer().size(), std::size_t{kRows});

    QSignalSpy exported(&window, &ui::MainWindow::timeSeriesExported);
    // Cancelled: nothing written.
    const QString cancelled = dir_.filePath(QStringLiteral("cancelled.csv"));
    window.exportTimeSeries(cancelled, false);
    QVERIFY(window.isExporting()); // in slices, not at once
    QToolButton* cancel = nullptr;
    for (QToolButton* b : window.findChildren<QToolButton*>()) {
        if (b->accessibleName() == QStringLiteral("Cancel the export")) {
            cancel = b;
        }
    }
    QVERIFY(cancel != nullptr && cancel->isVisible());
    cancel->click(); // before the first slice: the event loop has not run since the start
    QCOMPARE(exported.count(), 1);
    QCOMPARE(exported.last().at(1).toString(), QStringLiteral("cancelled"));
    QVERIFY(!window.isExporting());
    QVERIFY(!QFile::exists(cancelled));
    QVERIFY(QDir(dir_.path()).entryList({QStringLiteral("*.part-*")}).isEmpty());

    // A folder that does not exist: one message, nothing left behind.
    const QString nowhere = dir_.filePath(QStringLiteral("missing/folder/x.csv"));
    window.exportTimeSeries(nowhere, false);
    QCOMPARE(exported.count(), 2);
    QVERIFY2(exported.last().at(1).toString().startsWith(QStringLiteral("Cannot write ")),
             qPrintable(exported.last().at(1).toString()));
    QVERIFY(!window.isExporting());

    // Complete: every row, as the short export writes them.
    const QString all = dir_.filePath(QStringLiteral("long-all.csv"));
    window.exportTimeSeries(all, false);
    QVERIFY(window.isExporting());
    QVERIFY(QTest::qWaitFor([&] { return exported.count() == 3; }, 60000));
    QCOMPARE(exported.last().at(1).toString(), QString());
    QFile f(all);
    QVERIFY(f.open(QIODevice::ReadOnly | QIODevice::Text));
    const QStringList lines = QString::fromUtf8(f.readAll()).split('\n', Qt::SkipEmptyParts);
    QCOMPARE(lines.size(), kRows + 2);
    QCOMPARE(lines[1], QStringLiteral("t_s,gx"));
    QCOMPARE(lines[2], QStringLiteral("0,0"));
    QCOMPARE(lines.last().split(',')[1].toInt(), (kRows - 1) % 977);
    QCOMPARE(lines.last().split(',')[0].toDouble(), (kRows - 1) * 1e-3);
    QVERIFY(QDir(dir_.path()).entryList({QStringLiteral("*.part-*")}).isEmpty());
}

QTEST_MAIN(TestExport)
#include "tst_export.moc"
