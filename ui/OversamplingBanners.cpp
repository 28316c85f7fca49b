#include "OversamplingBanners.h"

#include "Banner.h"

#include <QAbstractButton>
#include <QSignalBlocker>
#include <QVBoxLayout>

namespace imutester::ui {

OversamplingBanners::OversamplingBanners(QWidget* parent)
    : QWidget(parent) {
    // The banners live in a box of their own, hidden while it is rebuilt and shown once: each
    // banner shown on its own relaid the whole window and resized (so replotted) the plot:
    // 38 ms of the GUI thread for the two banners of the first live verdict.
    setObjectName(QStringLiteral("oversamplingBanners"));
    setVisible(false);
    layout_ = new QVBoxLayout(this);
    layout_->setContentsMargins(0, 0, 0, 0);
    layout_->setSpacing(2);
}

QStringList OversamplingBanners::texts() const {
    QStringList texts;
    for (const Banner* banner : banners_) {
        texts << banner->text();
    }
    return texts;
}

void OversamplingBanners::showVerdicts(const std::vector<analysis::SensorOversampling>& sensors,
                                       bool showRepaired, bool showModel) {
    // Rebuilt only when the words change, so the buttons keep their state between refreshes.
    QStringList wanted;
    for (const analysis::SensorOversampling& s : sensors) {
        if (s.oversampled) {
            wanted << QString::fromStdString(s.message());
        }
    }
    if (wanted == texts()) {
        return;
    }
    if (wanted.size() == static_cast<qsizetype>(banners_.size())) {
        // The same sensors with new figures (a live refresh: "20 %" became "21 %"): the words
        // change in place. Rebuilding three styled banners took the GUI thread 30 ms.
        for (std::size_t i = 0; i < banners_.size(); ++i) {
            banners_[i]->setText(wanted[static_cast<qsizetype>(i)]);
        }
        return;
    }
    setVisible(false);
    for (Banner* banner : banners_) {
        layout_->removeWidget(banner);
        banner->hide();
        banner->deleteLater();
    }
    banners_.clear();
    for (const QString& text : wanted) {
        Banner* banner = addBanner(text, showRepaired, showModel);
        layout_->addWidget(banner);
        banners_.push_back(banner);
    }
    setVisible(!banners_.empty());
}

Banner* OversamplingBanners::addBanner(const QString& text, bool showRepaired, bool showModel) {
    auto* banner = new Banner(Banner::Kind::Warning, this);
    banner->setObjectName(QStringLiteral("oversamplingBanner"));
    banner->setText(text);
    QAbstractButton* repaired = banner->addAction(
        tr("Show repaired curve"), [this](bool on) { emit showRepairedToggled(on); }, true);
    // The state the view already has: set without the toggle that would tell the view so. The
    // view redraws on every toggle and its redraw rebuilds these banners, so an echoed toggle
    // rebuilt them without end (a stack overflow when the number of oversampled sensors changed
    // with an overlay shown).
    {
        const QSignalBlocker quiet(repaired);
        repaired->setChecked(showRepaired);
    }
    repaired->setToolTip(tr("Overlay the curve with the repeated readings removed (each run "
                            "of equal readings kept once, at the longer sample period)"));
    QAbstractButton* model = banner->addAction(
        tr("Show model"), [this](bool on) { emit showModelToggled(on); }, true);
    {
        const QSignalBlocker quiet(model);
        model->setChecked(showModel);
    }
    model->setToolTip(tr("Overlay the expected Allan deviation of white noise held for the "
                         "detected refresh ratio"));
    banner->setDetails(
        tr("Why the plot is distorted: the sensor delivers a new reading only every few "
           "polls; in between, the poller reads the same value again. Consecutive samples "
           "are then correlated, so the short-τ end of the Allan curve falls below the "
           "true white-noise level and bends instead of following the −½ slope. "
           "The leftmost point no longer measures the sensor's noise. Lower the polling rate "
           "to the sensor's output data rate, or analyse the repaired series."));
    banner->addAction(
        tr("Why?"), [banner](bool on) { banner->setDetailsVisible(on); }, true);
    return banner;
}

} // namespace imutester::ui
