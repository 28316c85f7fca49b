// Issue 23 items 4 and 5, a technician's second day: a header-less text recording opens timed
// and named, its mapping is remembered, and units that cannot be right are said in a banner
// that applies the suggestion; the topic picker sets a channel's unit. On the real window
// (offscreen), through its dialogs as a user meets them. The inputs are written here.
#include "AllanView.h"
#include "ColumnMappingDialog.h"
#include "LogOpenDialog.h"
#include "MainWindow.h"
#include "UnitCheckController.h"

#include "../logs/LogWriters.h"

#include "analysis/SourceHeader.h"
#include "io/TextTable.h"

#include <QAbstractButton>
#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QGuiApplication>
#include <QPointer>
#include <QProcess>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>

#include <cmath>
#include <functional>
#include <numbers>

using namespace imutester;

class TestTextMapping : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void headerlessRecordingOpensTimedAndNamed();
    void kindsNameTheChannelsAndTimeGivesTheRate();
    void aTimeColumnChosenInTheWindowTimesTheRows();
    void openRecentKeepsTheMappingAndTheShapeProposesIt();
    void implausibleUnitsRaiseABannerThatApplies();
    void theRealBagSaysMgAndDegreesAndThePickerSetsUnits();

private:
    QTemporaryDir dir_;
};

namespace {

constexpr double kG = 9.80665;

// The real recording: header-less "t wx wy wz ax ay az" at 10 Hz, a static IMU. gyroScale and
// accelScale turn rad/s and m/s2 into the file's units (57.3 and 1000/9.80665 for deg/s, mg);
// the time column is in seconds times timeScale.
QString writeRecording(const QTemporaryDir& dir, const QString& name, double gyroScale = 1.0,
                       double accelScale = 1.0, double timeScale = 1.0, int rows = 600) {
    const QString path = dir.filePath(name);
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly)) {
        return {};
    }
    const double w[3] = {0.0087, -0.0262, 0.0349}; // a bias of 0.5, -1.5, 2 deg/s
    const double a[3] = {0.12, -1.5, 9.69};        // |a| = 9.806
    QByteArray text;
    for (int i = 0; i < rows; ++i) {
        text += QByteArray::number(i * 0.1 * timeScale, 'f', 3);
        for (int k = 0; k < 6; ++k) {
            const double wobble = (((i * 7919 + k * 104729) % 201) - 100) * 1e-4;
            const double v =
                k < 3 ? (w[k] + 0.1 * wobble) * gyroScale : (a[k - 3] + wobble) * accelScale;
            text += ' ' + QByteArray::number(v, 'g', 9);
        }
        text += '\n';
    }
    f.write(text);
    return path;
}

// Calls act with the next modal dialog of type D once it is shown, then stops looking; the
// watcher is returned (deleting it stops it).
template <class D> QPointer<QTimer> onNextDialog(std::function<void(D&)> act) {
    auto* timer = new QTimer;
    timer->setInterval(20);
    QObject::connect(timer, &QTimer::timeout, [timer, act] {
        if (auto* d = qobject_cast<D*>(QApplication::activeModalWidget())) {
            timer->stop();
            timer->deleteLater();
            act(*d);
        }
    });
    timer->start();
    return timer;
}

// With IMUTESTER_SHOT_DIR set (scripts/text-mapping-shots.sh, under Xvfb): the screen as
// ImageMagick's import sees it, for the report and the docs; nothing otherwise.
void shot(const QString& name) {
    const QString dir = qEnvironmentVariable("IMUTESTER_SHOT_DIR");
    if (dir.isEmpty()) {
        return;
    }
    QTest::qWait(700);
    QProcess::execute(QStringLiteral("import"),
                      {QStringLiteral("-window"), QStringLiteral("root"),
                       dir + QLatin1Char('/') + name + QStringLiteral(".png")});
}
// The window over the whole screen when screenshots are taken.
void place(ui::MainWindow& window) {
    if (!qEnvironmentVariable("IMUTESTER_SHOT_DIR").isEmpty()) {
        window.setGeometry(QGuiApplication::primaryScreen()->availableGeometry());
    }
    window.show();
}
// Waits for the Allan view's result when screenshots are taken (a picture of the analysis).
void settle(ui::MainWindow& window) {
    if (qEnvironmentVariable("IMUTESTER_SHOT_DIR").isEmpty()) {
        return;
    }
    ui::AllanView* view = window.allanView();
    (void)QTest::qWaitFor([&] { return !view->busy() && !view->result().channels.empty(); }, 20000);
}

QTableWidget* mappingColumns(QWidget& dialog) {
    return dialog.findChild<QTableWidget*>(QStringLiteral("mappingColumns"));
}
QComboBox* box(QTableWidget* table, int row, int column) {
    return qobject_cast<QComboBox*>(table->cellWidget(row, column));
}
QStringList channelNames(QTableWidget* table) {
    QStringList names;
    for (int r = 0; r < table->rowCount(); ++r) {
        names << table->item(r, 3)->text();
    }
    return names;
}

QStringList names(const analysis::DataSet& set) {
    QStringList out;
    for (const analysis::Channel& c : set.channels) {
        out << QString::fromStdString(c.name);
    }
    return out;
}

// The first value of a channel in its unit.
double firstValue(const analysis::Channel& c) {
    const std::vector<double> v = analysis::leadingValues(c, 1);
    return v.empty() ? std::nan("") : v.front();
}

// Opens path in window, handing the mapping dialog to act (which accepts or rejects it).
bool openThroughDialog(ui::MainWindow& window, const QString& path,
                       std::function<void(ui::ColumnMappingDialog&)> act) {
    QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
    onNextDialog<ui::ColumnMappingDialog>(std::move(act));
    window.openFile(path);
    return opened.wait(10000);
}

// Waits for the unit check of the data on screen.
bool unitsChecked(ui::MainWindow& window) {
    QSignalSpy checked(window.unitCheck(), &ui::UnitCheckController::checked);
    return checked.wait(10000);
}

} // namespace

void TestTextMapping::initTestCase() {
    QStandardPaths::setTestModeEnabled(true);
    QSettings().clear();
    QVERIFY(dir_.isValid());
}

// Item 4: it opened as columns 1..7, all ticked including the time, all Other, at 1 Hz.
void TestTextMapping::headerlessRecordingOpensTimedAndNamed() {
    const QString path = writeRecording(dir_, QStringLiteral("static.txt"));
    ui::MainWindow window;
    place(window);
    QStringList kinds, units, channels;
    QList<bool> ticked;
    double rate = 0.0;
    QVERIFY(openThroughDialog(window, path, [&](ui::ColumnMappingDialog& d) {
        QTableWidget* t = mappingColumns(d);
        for (int r = 0; r < t->rowCount(); ++r) {
            kinds << box(t, r, 1)->currentText();
            units << box(t, r, 2)->currentText();
            ticked << (t->item(r, 0)->checkState() == Qt::Checked);
        }
        channels = channelNames(t);
        rate = d.findChild<QDoubleSpinBox*>(QStringLiteral("mappingRate"))->value();
        shot(QStringLiteral("1-mapping-dialog-headerless"));
        d.accept();
    }));
    QCOMPARE(kinds, (QStringList{"Time", "Gyroscope", "Gyroscope", "Gyroscope", "Accelerometer",
                                 "Accelerometer", "Accelerometer"}));
    QCOMPARE(units, (QStringList{"s", "rad/s", "rad/s", "rad/s", "m/s2", "m/s2", "m/s2"}));
    QCOMPARE(ticked, (QList<bool>{false, true, true, true, true, true, true}));
    QCOMPARE(channels, (QStringList{"(time)", "gx", "gy", "gz", "ax", "ay", "az"}));
    QCOMPARE(rate, 10.0);
    const analysis::DataSet* data = window.dataSet();
    QVERIFY(data != nullptr);
    QCOMPARE(data->sampleRateHz, 10.0);
    QCOMPARE(names(*data), (QStringList{"gx", "gy", "gz", "ax", "ay", "az"}));
    QCOMPARE(data->channel("gx")->unit, std::string("rad/s"));
    QCOMPARE(data->channel("az")->unit, std::string("m/s2"));
    QVERIFY(data->channel("az")->sensor == noise::Sensor::Accelerometer);
    QVERIFY(std::fabs(firstValue(*data->channel("az")) - 9.684) < 1e-9); // 9.69 - 0.006
    // Right units: no banner.
    QVERIFY(unitsChecked(window));
    QCOMPARE(window.unitCheck()->bannerText(), QString());
    settle(window);
    shot(QStringLiteral("2-window-headerless-named"));
}

// Item 4: the dialog has a time kind; the channel names follow the kinds.
void TestTextMapping::kindsNameTheChannelsAndTimeGivesTheRate() {
    // Header-less, the time last and in ms at 100 Hz: nothing proposes a rate.
    const QString path = dir_.filePath(QStringLiteral("time_last.txt"));
    QFile f(path);
    QVERIFY(f.open(QIODevice::WriteOnly));
    for (int i = 0; i < 50; ++i) {
        f.write(QByteArray::number(0.01 * (i % 3)) + ' ' + QByteArray::number(-0.02 * (i % 5)) +
                ' ' + QByteArray::number(1.0 + 0.001 * (i % 7)) + ' ' +
                QByteArray::number(5000 + 10 * i) + '\n');
    }
    f.close();
    const io::TextTable table = io::loadTextTable(path.toStdString());
    ui::ColumnMappingDialog dialog(table, analysis::defaultMapping(table));
    QTableWidget* t = mappingColumns(dialog);
    auto* analyse = [&] {
        for (QPushButton* b : dialog.findChildren<QPushButton*>()) {
            if (b->text() == QStringLiteral("Analyse")) {
                return b;
            }
        }
        return static_cast<QPushButton*>(nullptr);
    }();
    QVERIFY(analyse != nullptr);
    QVERIFY(!analyse->isEnabled()); // no rate yet
    QCOMPARE(channelNames(t), (QStringList{"1", "2", "3", "4"}));
    QComboBox* kind3 = box(t, 3, 1);
    const int time = kind3->findText(QStringLiteral("Time"));
    QVERIFY(time >= 0);
    kind3->setCurrentIndex(time);
    box(t, 3, 2)->setCurrentText(QStringLiteral("ms"));
    QVERIFY(analyse->isEnabled());
    QCOMPARE(dialog.findChild<QDoubleSpinBox*>(QStringLiteral("mappingRate"))->value(), 100.0);
    QCOMPARE(t->item(3, 0)->checkState(), Qt::Unchecked);
    for (int r = 0; r < 3; ++r) {
        box(t, r, 1)->setCurrentIndex(box(t, r, 1)->findText(QStringLiteral("Accelerometer")));
    }
    QCOMPARE(channelNames(t), (QStringList{"ax", "ay", "az", "(time)"}));
    // The user makes the first a gyroscope: the names follow.
    box(t, 0, 1)->setCurrentIndex(box(t, 0, 1)->findText(QStringLiteral("Gyroscope")));
    QCOMPARE(channelNames(t), (QStringList{"gx", "ax", "ay", "(time)"}));
    const analysis::ColumnMapping m = dialog.mapping();
    QCOMPARE(m.timeColumn, std::string("4"));
    QCOMPARE(m.timeToSeconds, 1e-3);
    QCOMPARE(m.columns, (std::vector<std::string>{"1", "2", "3"}));
    const analysis::DataSet set = analysis::makeDataSet(table, m);
    QCOMPARE(names(set), (QStringList{"gx", "ax", "ay"}));
}

// Item 4: a time column marked in the window's dialog gives the rate over every row.
void TestTextMapping::aTimeColumnChosenInTheWindowTimesTheRows() {
    // "t" in microseconds, 10 Hz: by its spacing (1e5 us) the unit is found: us.
    const QString path = writeRecording(dir_, QStringLiteral("micros.txt"), 1.0, 1.0, 1e6);
    ui::MainWindow window;
    place(window);
    QString unit;
    QVERIFY(openThroughDialog(window, path, [&](ui::ColumnMappingDialog& d) {
        unit = box(mappingColumns(d), 0, 2)->currentText();
        d.accept();
    }));
    QCOMPARE(unit, QStringLiteral("us"));
    QCOMPARE(window.dataSet()->sampleRateHz, 10.0);
    // The user says the time is in ms (wrong, but theirs): 1000 times slower.
    QVERIFY(openThroughDialog(window, path, [&](ui::ColumnMappingDialog& d) {
        box(mappingColumns(d), 0, 2)->setCurrentText(QStringLiteral("ms"));
        shot(QStringLiteral("3-mapping-dialog-time-unit"));
        d.accept();
    }));
    QCOMPARE(window.dataSet()->sampleRateHz, 0.01);
    QCOMPARE(window.dataSet()->rateOrigin, std::string("time column 1"));
}

// Item 4: Open Recent forgot it all; the next file of the same shape is proposed the same.
void TestTextMapping::openRecentKeepsTheMappingAndTheShapeProposesIt() {
    const QString path = writeRecording(dir_, QStringLiteral("remembered.txt"));
    ui::MainWindow window;
    window.show();
    // The user unticks gz and says the gyroscope is in deg/s.
    QVERIFY(openThroughDialog(window, path, [&](ui::ColumnMappingDialog& d) {
        QTableWidget* t = mappingColumns(d);
        t->item(3, 0)->setCheckState(Qt::Unchecked);
        for (int r = 1; r <= 3; ++r) {
            box(t, r, 2)->setCurrentText(QStringLiteral("deg/s"));
        }
        d.accept();
    }));
    QCOMPARE(names(*window.dataSet()), (QStringList{"gx", "gy", "ax", "ay", "az"}));
    window.openFile(dir_.filePath(QStringLiteral("static.txt"))); // another file between
    onNextDialog<ui::ColumnMappingDialog>([](ui::ColumnMappingDialog& d) { d.accept(); });
    QVERIFY(QTest::qWaitFor([&] { return window.dataSet()->source.ends_with("static.txt"); }));
    QVERIFY(!window.isOpening());

    // File > Open Recent > remembered.txt: no dialog, the mapping as the user left it.
    QAction* recent = nullptr;
    for (QAction* a : window.findChildren<QAction*>()) {
        if (a->text() == QStringLiteral("remembered.txt")) {
            recent = a;
        }
    }
    QVERIFY(recent != nullptr);
    bool asked = false;
    QPointer<QTimer> watcher =
        onNextDialog<ui::ColumnMappingDialog>([&](ui::ColumnMappingDialog& d) {
            asked = true;
            d.accept();
        });
    QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
    recent->trigger();
    QVERIFY(opened.wait(10000));
    QVERIFY(!asked);
    const analysis::DataSet* data = window.dataSet();
    QCOMPARE(names(*data), (QStringList{"gx", "gy", "ax", "ay", "az"}));
    QCOMPARE(data->channel("gx")->unit, std::string("deg/s"));
    QCOMPARE(data->sampleRateHz, 10.0);
    delete watcher; // it waits for no dialog now

    // A new file of the same shape: proposed as the last one was confirmed.
    const QString next = writeRecording(dir_, QStringLiteral("next_day.txt"));
    QString gyroUnit;
    Qt::CheckState gz = Qt::Checked;
    QVERIFY(openThroughDialog(window, next, [&](ui::ColumnMappingDialog& d) {
        gyroUnit = box(mappingColumns(d), 1, 2)->currentText();
        gz = mappingColumns(d)->item(3, 0)->checkState();
        d.accept();
    }));
    QCOMPARE(gyroUnit, QStringLiteral("deg/s"));
    QCOMPARE(gz, Qt::Unchecked);
    QCOMPARE(window.dataSet()->sampleRateHz, 10.0); // its own time column's rate
}

// Item 5: mg and deg/s taken as m/s2 and rad/s: az = 988 "m/s2" at rest.
void TestTextMapping::implausibleUnitsRaiseABannerThatApplies() {
    const QString path =
        writeRecording(dir_, QStringLiteral("mg_dps.txt"), 180.0 / std::numbers::pi, 1000.0 / kG);
    ui::MainWindow window;
    place(window);
    // The columns declared as the bag declares them.
    analysis::ColumnMapping declared;
    for (int k = 2; k <= 7; ++k) {
        const bool gyro = k <= 4;
        declared.kinds.push_back(
            {std::to_string(k), gyro ? "rad/s" : "m/s2",
             gyro ? noise::Sensor::Gyroscope : noise::Sensor::Accelerometer, 0.0, "",
             std::string(1, gyro ? 'g' : 'a') + static_cast<char>('x' + (k - 2) % 3)});
    }
    QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
    window.openFile(path, declared);
    QVERIFY(opened.wait(10000));
    QVERIFY(unitsChecked(window));
    const QString text = window.unitCheck()->bannerText();
    QVERIFY2(text.contains(QStringLiteral("ax, ay, az")) && text.contains(QStringLiteral("mg")) &&
                 text.contains(QStringLiteral("gx, gy, gz")) &&
                 text.contains(QStringLiteral("deg/s")) && text.contains(QStringLiteral("mg_dps")),
             qPrintable(text));
    QCOMPARE(window.unitCheck()->suggestions().size(), std::size_t{2});
    settle(window);
    shot(QStringLiteral("4-unit-banner-text-file"));
    // The banner's button shows the data in the suggested units.
    QAbstractButton* apply = nullptr;
    for (QAbstractButton* b : window.findChild<QWidget*>(QStringLiteral("unitBanner"))
                                  ->findChildren<QAbstractButton*>()) {
        if (b->text().contains(QStringLiteral("Suggested"))) {
            apply = b;
        }
    }
    QVERIFY(apply != nullptr);
    QSignalSpy rechecked(window.unitCheck(), &ui::UnitCheckController::checked);
    apply->click();
    const analysis::DataSet* data = window.dataSet();
    QCOMPARE(data->channel("az")->unit, std::string("g"));
    // 9.684 m/s2 written in mg (9 digits), shown in g.
    QVERIFY(std::fabs(firstValue(*data->channel("az")) - 9.684 / kG) < 1e-8);
    QCOMPARE(data->channel("gx")->unit, std::string("deg/s"));
    QVERIFY(rechecked.wait(10000));
    QCOMPARE(window.unitCheck()->bannerText(), QString());
    settle(window);
    shot(QStringLiteral("5-units-applied"));
}

// Item 5: the real .db3 bag holds mg and deg/s under sensor_msgs/Imu (m/s2, rad/s): the window
// showed az = 988 m/s2 and the gyroscope 57 times too large. The banner says so; the topic
// picker's unit boxes read it right.
void TestTextMapping::theRealBagSaysMgAndDegreesAndThePickerSetsUnits() {
    auto samples = test::logwriters::makeSamples(400, 100.0, 5);
    for (auto& s : samples) {
        for (int i = 0; i < 3; ++i) {
            s.g[i] *= 180.0 / std::numbers::pi; // a bias of 0.57 .. 1.7 deg/s
            s.a[i] *= 1000.0 / kG;
        }
    }
    QVERIFY(QDir().mkpath(dir_.filePath(QStringLiteral("bag"))));
    const QString bag = QString::fromStdString(test::logwriters::sqliteBag(
        dir_.filePath(QStringLiteral("bag")).toStdString(), "imu", samples));
    ui::MainWindow window;
    place(window);
    QSignalSpy opened(&window, &ui::MainWindow::fileOpened);
    onNextDialog<ui::LogOpenDialog>([](ui::LogOpenDialog& d) { d.accept(); });
    window.openLog(bag);
    QVERIFY(opened.wait(10000));
    QVERIFY(unitsChecked(window));
    const QString text = window.unitCheck()->bannerText();
    QVERIFY2(text.contains(QStringLiteral("mg")) && text.contains(QStringLiteral("57.3")),
             qPrintable(text));
    settle(window);
    shot(QStringLiteral("6-unit-banner-db3"));

    // The picker: each field's unit, the file's first; the user sets deg/s and mg.
    QSignalSpy again(&window, &ui::MainWindow::fileOpened);
    QStringList fileUnits;
    onNextDialog<ui::LogOpenDialog>([&](ui::LogOpenDialog& d) {
        auto* fields = d.findChild<QTableWidget*>(QStringLiteral("fields"));
        for (int r = 0; r < fields->rowCount(); ++r) {
            auto* unit = qobject_cast<QComboBox*>(fields->cellWidget(r, 1));
            if (fields->item(r, 0)->checkState() != Qt::Checked || unit == nullptr) {
                continue;
            }
            fileUnits << unit->currentText();
            if (unit->currentText().startsWith(QStringLiteral("rad"))) {
                unit->setCurrentText(QStringLiteral("deg/s"));
            } else if (unit->currentText().startsWith(QStringLiteral("m/s"))) {
                unit->setCurrentText(QStringLiteral("mg"));
            }
        }
        for (int r = fields->rowCount() - 1; r >= 0; --r) {
            if (fields->item(r, 0)->checkState() == Qt::Checked) {
                fields->scrollToItem(fields->item(r, 0)); // the axes in the picture
            }
        }
        shot(QStringLiteral("7-topic-picker-units"));
        d.accept();
    });
    window.openLog(bag);
    QVERIFY(again.wait(10000));
    QVERIFY2(fileUnits.filter(QStringLiteral("rad")).size() == 3 &&
                 fileUnits.filter(QStringLiteral("m/s")).size() == 3,
             qPrintable(fileUnits.join(QLatin1Char(','))));
    const analysis::DataSet* data = window.dataSet();
    const analysis::Channel* gx = data->channel("gx");
    const analysis::Channel* az = data->channel("az");
    QVERIFY(gx != nullptr && az != nullptr);
    QCOMPARE(gx->unit, std::string("deg/s"));
    QCOMPARE(firstValue(*gx), samples[0].g[0]); // the file's deg/s, not 57.3 times them
    QCOMPARE(az->unit, std::string("g"));
    QCOMPARE(firstValue(*az), samples[0].a[2] * 1e-3);
    QVERIFY(unitsChecked(window));
    QCOMPARE(window.unitCheck()->bannerText(), QString());
}

QTEST_MAIN(TestTextMapping)
#include "tst_text_mapping.moc"
