// Export from the real window: every image format, the Allan table, the time series.
#include "AllanView.h"
#include "ConnectionBar.h"
#include "MainWindow.h"
#include "PlotExporter.h"
#include "TimeSeriesView.h"

#include <QApplication>
#include <QComboBox>
#include <QDialog>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QKeyEvent>
#include <QLineEdit>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSvgRenderer>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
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
    void exportsSayWhatWhereAndWhen();
    void wholeViewKeepsTheAllanLegend();
    void exportShortcutFromThePortBox();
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
    // The comment lines (what, the source, the date, each channel's fit), then the header.
    qsizetype header = 0;
    while (header < lines.size() && lines[header].startsWith(QLatin1Char('#'))) {
        ++header;
    }
    QCOMPARE(static_cast<std::size_t>(lines.size() - header - 1), points);
    QVERIFY(lines[header].startsWith(QStringLiteral("channel,unit,tau,m,n,dev")));
    const QStringList first = lines[header + 1].split(',');
    QCOMPARE(first[0], QStringLiteral("gx"));
    QCOMPARE(first[5].toDouble(), result.channels[0].deviation.points[0].dev);
}

namespace {
void keepForTheReport(const QString& path);
} // namespace

// Issue 23 item 6: the table says its source, date and fit; the image its title; the names
// proposed come from the source and the unit, not allan.png for every board.
void TestExport::exportsSayWhatWhereAndWhen() {
    const analysis::AllanJobResult& result = window_->allanView()->result();
    const QString csv = dir_.filePath(QStringLiteral("told.csv"));
    const QString json = dir_.filePath(QStringLiteral("told.json"));
    QCOMPARE(window_->exportAllanTable(csv), QString());
    QCOMPARE(window_->exportAllanTable(json), QString());
    QFile cf(csv);
    QVERIFY(cf.open(QIODevice::ReadOnly | QIODevice::Text));
    const QString text = QString::fromUtf8(cf.readAll());
    QVERIFY2(text.contains(QStringLiteral("# source: ") + QStringLiteral(IMUTESTER_TEST_DATA) +
                           QStringLiteral("/ui/white_noise_100hz.csv\n")),
             qPrintable(text.left(400)));
    const QString today = QDateTime::currentDateTimeUtc().toString(QStringLiteral("yyyy-MM-dd"));
    QVERIFY(text.contains(QStringLiteral("# exported: ") + today));
    // Each channel's fit: its five terms, N as the window's table has it.
    const analysis::AllanChannelResult& gx = result.channels.at(0);
    QVERIFY(gx.fit.has_value());
    const QString fitLine = text.section(QStringLiteral("# fit gx: "), 1).section('\n', 0, 0);
    for (const char* term : {"Q ", ", N ", ", B ", ", K ", ", R "}) {
        QVERIFY2(fitLine.contains(QLatin1String(term)), qPrintable(fitLine));
    }

    QFile jf(json);
    QVERIFY(jf.open(QIODevice::ReadOnly));
    const QJsonObject doc = QJsonDocument::fromJson(jf.readAll()).object();
    QVERIFY(doc.value(QStringLiteral("source")).toString().endsWith("white_noise_100hz.csv"));
    QVERIFY(doc.value(QStringLiteral("exported")).toString().startsWith(today));
    const QJsonObject n = doc.value(QStringLiteral("channels"))
                              .toArray()[0]
                              .toObject()
                              .value(QStringLiteral("fit"))
                              .toObject()
                              .value(QStringLiteral("terms"))
                              .toObject()
                              .value(QStringLiteral("N"))
                              .toObject();
    QCOMPARE(n.value(QStringLiteral("value")).toDouble(), (*gx.fit)[noise::NoiseTerm::N].value);
    QCOMPARE(n.value(QStringLiteral("resolved")).toBool(), (*gx.fit)[noise::NoiseTerm::N].resolved);

    // Names from the source, the statistic and the unit.
    const QString png = window_->proposedExportName(QStringLiteral("png"));
    QVERIFY2(png.startsWith(QStringLiteral("white_noise_100hz_oadev")) && png.endsWith(".png"),
             qPrintable(png));
    QVERIFY(!png.contains(QLatin1Char('/')));
    QVERIFY(window_->proposedExportName(QStringLiteral("csv")).endsWith(QStringLiteral(".csv")));

    // The image's title: source, channels, date (an SVG keeps it as its <title>).
    const QString svg = dir_.filePath(QStringLiteral("titled.svg"));
    QCOMPARE(
        window_->exportImage(svg, ui::ImageExportDialog::Target::AllanPlot, QSize(900, 600), 96.0),
        QString());
    QFile sf(svg);
    QVERIFY(sf.open(QIODevice::ReadOnly));
    const QString title = QString::fromUtf8(sf.readAll())
                              .section(QStringLiteral("<title>"), 1)
                              .section(QStringLiteral("</title>"), 0, 0);
    QVERIFY2(title.contains(QStringLiteral("white_noise_100hz.csv")) &&
                 title.contains(QStringLiteral("OADEV of gx")) && title.contains(today),
             qPrintable(title));
    // And on the picture: dark pixels (the title's text) in the band above the plot.
    const QString titled = dir_.filePath(QStringLiteral("titled.png"));
    QCOMPARE(window_->exportImage(titled, ui::ImageExportDialog::Target::AllanPlot, QSize(900, 600),
                                  96.0),
             QString());
    QImage image;
    QVERIFY(image.load(titled));
    int dark = 0;
    for (int y = 0; y < 14; ++y) {
        for (int x = 0; x < image.width(); ++x) {
            dark += qGray(image.pixel(x, y)) < 100;
        }
    }
    QVERIFY2(dark > 50, qPrintable(QString::number(dark)));
    keepForTheReport(titled);
}

// Issue 23 item 6: the whole view at the Allan plot's own size lays the Allan plot out at its
// screen size at least (scaled down), so its legend keeps every column.
void TestExport::wholeViewKeepsTheAllanLegend() {
    QCustomPlot* plot = window_->allanView()->plot();
    plot->replot();
    const QSize screen = plot->size();
    const QString path = dir_.filePath(QStringLiteral("whole-at-screen.png"));
    QCOMPARE(window_->exportImage(path, ui::ImageExportDialog::Target::WholeView, screen, 96.0),
             QString());
    // The legend's place in the last painting (the export's) is kept until the plot replots: it
    // had the width its columns need (laid out at a part of its width before, it was cut).
    const QRect legend = plot->legend->outerRect();
    QVERIFY2(legend.left() >= 0 && legend.right() < screen.width() &&
                 legend.width() >= plot->legend->minimumOuterSizeHint().width(),
             qPrintable(QStringLiteral("legend %1 px from %2, needs %3 px")
                            .arg(legend.width())
                            .arg(legend.left())
                            .arg(plot->legend->minimumOuterSizeHint().width())));
    keepForTheReport(path);
    plot->replot();
}

namespace {

// With IMUTESTER_SHOTS set (a folder), a copy of an exported image for the report.
void keepForTheReport(const QString& path) {
    const QString folder = qEnvironmentVariable("IMUTESTER_SHOTS");
    if (!folder.isEmpty()) {
        const QString copy = folder + QStringLiteral("/export-") + QFileInfo(path).fileName();
        QFile::remove(copy);
        QFile::copy(path, copy);
    }
}

// A line edit as X11's key bindings make every one (and the Port box's): it claims Ctrl+E (End)
// for itself, so a window shortcut on it never fires unless the window takes it first. The
// offscreen platform has Windows' bindings, where a line edit leaves Ctrl+E alone.
class EmacsLineEdit : public QLineEdit {
public:
    using QLineEdit::QLineEdit;

protected:
    bool event(QEvent* e) override {
        if (e->type() == QEvent::ShortcutOverride) {
            const auto* key = static_cast<QKeyEvent*>(e);
            if (key->key() == Qt::Key_E && key->modifiers() == Qt::ControlModifier) {
                e->accept();
                return true;
            }
        }
        return QLineEdit::event(e);
    }
};

// Presses Ctrl+E on target; the class of the modal dialog it opened ("" for none), rejected.
QString modalOpenedByCtrlE(QWidget* target) {
    QString opened;
    QTimer poll;
    QObject::connect(&poll, &QTimer::timeout, [&opened] {
        if (QWidget* modal = QApplication::activeModalWidget()) {
            opened = QString::fromLatin1(modal->metaObject()->className());
            static_cast<QDialog*>(modal)->reject();
        }
    });
    poll.start(20);
    QTest::keyClick(target, Qt::Key_E, Qt::ControlModifier);
    poll.stop();
    return opened;
}

} // namespace

// Issue 23 item 6: Ctrl+E opens the image export wherever the focus is, the Port box (where it
// lands after opening a file) included: there a line edit takes Ctrl+E as End on X11.
void TestExport::exportShortcutFromThePortBox() {
    window_->activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(window_.get()));
    auto* port = window_->connectionBar()->findChild<QComboBox*>(QStringLiteral("portCombo"));
    QVERIFY(port != nullptr && port->lineEdit() != nullptr);
    port->lineEdit()->setFocus();
    QVERIFY(QTest::qWaitFor([&] { return port->lineEdit()->hasFocus(); }, 2000));
    QCOMPARE(modalOpenedByCtrlE(port->lineEdit()),
             QStringLiteral("imutester::ui::ImageExportDialog"));
    // A field that claims Ctrl+E, as the Port box does on X11.
    auto* field = new EmacsLineEdit(window_->connectionBar());
    field->show();
    window_->activateWindow(); // back from the dialog
    QVERIFY(QTest::qWaitForWindowActive(window_.get()));
    field->setFocus();
    QVERIFY(QTest::qWaitFor([&] { return field->hasFocus(); }, 2000));
    QCOMPARE(modalOpenedByCtrlE(field), QStringLiteral("imutester::ui::ImageExportDialog"));
    delete field;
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
