// The Allan view's oversampling banners. A crash found while the views were split (issue 28):
// with "Show repaired curve" on, a change in the number of oversampled sensors rebuilt the
// banners, each new banner's button was set to the view's state and told the view so, the view
// redrew, the redraw rebuilt the banners again... until the stack overflowed.

#include "OversamplingBanners.h"

#include <QAbstractButton>
#include <QSignalSpy>
#include <QTest>

using namespace imutester;

class TestOversamplingBanners : public QObject {
    Q_OBJECT
private slots:
    void newBannersTakeTheStateWithoutEchoingIt();
    void aViewThatRedrawsOnEveryToggleStops();
    void aUsersClickIsStillTold();
};

namespace {

std::vector<analysis::SensorOversampling> oversampled(int count) {
    std::vector<analysis::SensorOversampling> sensors;
    const noise::Sensor kinds[] = {noise::Sensor::Accelerometer, noise::Sensor::Gyroscope,
                                   noise::Sensor::Magnetometer};
    for (int i = 0; i < count; ++i) {
        analysis::SensorOversampling s;
        s.sensor = kinds[i];
        s.determined = true;
        s.oversampled = true;
        s.repeatFraction = 0.8;
        s.pollingRateHz = 75.0;
        s.refreshRateHz = 15.0;
        s.refreshRatio = 5.0;
        sensors.push_back(s);
    }
    return sensors;
}

QAbstractButton* button(ui::OversamplingBanners& banners, const QString& text) {
    for (QAbstractButton* b : banners.findChildren<QAbstractButton*>()) {
        if (b->text() == text) {
            return b;
        }
    }
    return nullptr;
}

} // namespace

void TestOversamplingBanners::newBannersTakeTheStateWithoutEchoingIt() {
    ui::OversamplingBanners banners;
    QSignalSpy repaired(&banners, &ui::OversamplingBanners::showRepairedToggled);
    QSignalSpy model(&banners, &ui::OversamplingBanners::showModelToggled);
    banners.showVerdicts(oversampled(1), true, true);
    banners.showVerdicts(oversampled(3), true, false);
    QCOMPARE(banners.texts().size(), 3);
    QCOMPARE(repaired.count(), 0);
    QCOMPARE(model.count(), 0);
}

// As AllanView: every toggle redraws, and the redraw shows the verdicts again.
void TestOversamplingBanners::aViewThatRedrawsOnEveryToggleStops() {
    ui::OversamplingBanners banners;
    int sensors = 1;
    int redraws = 0;
    connect(&banners, &ui::OversamplingBanners::showRepairedToggled, &banners, [&](bool on) {
        QVERIFY(++redraws < 10);
        banners.showVerdicts(oversampled(sensors), on, false);
    });
    banners.showVerdicts(oversampled(1), true, false);
    sensors = 2;
    banners.showVerdicts(oversampled(2), true, false);
    sensors = 3;
    banners.showVerdicts(oversampled(3), true, false);
    QCOMPARE(banners.texts().size(), 3);
    QCOMPARE(redraws, 0);
}

void TestOversamplingBanners::aUsersClickIsStillTold() {
    ui::OversamplingBanners banners;
    banners.show();
    banners.showVerdicts(oversampled(1), false, false);
    QSignalSpy repaired(&banners, &ui::OversamplingBanners::showRepairedToggled);
    QAbstractButton* b = button(banners, QStringLiteral("Show repaired curve"));
    QVERIFY(b != nullptr);
    b->click();
    QCOMPARE(repaired.count(), 1);
    QCOMPARE(repaired.at(0).at(0).toBool(), true);
}

QTEST_MAIN(TestOversamplingBanners)
#include "tst_oversampling_banners.moc"
