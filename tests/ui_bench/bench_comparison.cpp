// The comparison view's responsiveness (issue 25): 10 units x 9 axes, each curve the octave
// points of an 8-hour recording at 1 kHz (23 points, as judge::judgeRecording gives them), with
// the fitted models and their bands. Prints the longest time the GUI thread spends in one step
// (setBatch, switching the axis, showing the models) against the issue's 50 ms.
// Run: QT_QPA_PLATFORM=offscreen build/tests/bench_comparison
#include "ComparisonView.h"

#include "noise/NoiseCoefficients.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QElapsedTimer>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

using namespace imutester;

namespace {

std::shared_ptr<judge::BatchReport> syntheticBatch() {
    auto batch = std::make_shared<judge::BatchReport>();
    batch->spec = judge::parseSpec(R"json({"name": "bench", "sensor": "gyro", "limits": {
        "N": {"max": 0.03, "unit": "deg/s/sqrt(Hz)"}, "B": {"max": 20, "unit": "deg/h"}}})json",
                                   "bench.json");
    const char* axes[] = {"ax", "ay", "az", "gx", "gy", "gz", "mx", "my", "mz"};
    for (int u = 0; u < 10; ++u) {
        judge::UnitReport unit;
        unit.unit = "unit" + std::to_string(u + 1);
        unit.file = unit.unit + ".csv";
        for (const char* a : axes) {
            judge::UnitCurve c;
            c.channel = a;
            c.model.N = 0.02 * (1.0 + 0.03 * u);
            c.model.B = 0.002;
            c.model.K = 1e-4;
            judge::AxisVerdict v;
            v.channel = a;
            judge::TermVerdict t;
            t.key = "N";
            t.unit = "deg/s/sqrt(Hz)";
            t.value = c.model.N;
            t.sigma = 1e-4;
            t.limit = 0.03;
            t.verdict = judge::Verdict::Pass;
            v.terms.push_back(t);
            unit.axes.push_back(v);
            for (int k = 0; k < 23; ++k) {
                const double tau = 1e-3 * std::pow(2.0, k);
                const double dev = std::sqrt(noise::modelAllanVariance(c.model, tau));
                c.tau.push_back(tau);
                c.dev.push_back(dev);
                c.low.push_back(0.95 * dev);
                c.high.push_back(1.05 * dev);
                c.band.tau.push_back(tau);
                c.band.model.push_back(dev);
                c.band.low.push_back(0.9 * dev);
                c.band.high.push_back(1.1 * dev);
            }
            unit.curves.push_back(std::move(c));
        }
        judge::settleUnit(unit);
        batch->units.push_back(std::move(unit));
    }
    return batch;
}

} // namespace

int main(int argc, char** argv) {
    QApplication app(argc, argv);
    ui::ComparisonView view;
    view.resize(1200, 900);
    view.show();
    const auto batch = syntheticBatch();
    QElapsedTimer t;
    t.start();
    view.setBatch(batch);
    app.processEvents();
    const double setMs = t.nsecsElapsed() / 1e6;
    // The axis switched through every axis five times, without and then with the models.
    double worst[2] = {0.0, 0.0};
    double sum[2] = {0.0, 0.0};
    int count[2] = {0, 0};
    for (int models = 0; models < 2; ++models) {
        view.modelsShown()->setChecked(models == 1);
        app.processEvents();
        for (int round = 0; round < 5; ++round) {
            for (int i = 0; i < view.axisChooser()->count(); ++i) {
                t.restart();
                view.axisChooser()->setCurrentIndex(i);
                app.processEvents();
                const double ms = t.nsecsElapsed() / 1e6;
                worst[models] = std::max(worst[models], ms);
                sum[models] += ms;
                ++count[models];
            }
        }
    }
    std::printf("{\"units\": 10, \"axes\": 9, \"set_batch_ms\": %.1f, \"axis_switch_ms\": "
                "{\"mean\": %.1f, \"worst\": %.1f}, \"axis_switch_with_models_ms\": {\"mean\": "
                "%.1f, \"worst\": %.1f}}\n",
                setMs, sum[0] / count[0], worst[0], sum[1] / count[1], worst[1]);
    return 0;
}
