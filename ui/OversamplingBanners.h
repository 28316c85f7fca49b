#pragma once

#include "analysis/SensorOversampling.h"

#include <QStringList>
#include <QWidget>

#include <vector>

class QVBoxLayout;

namespace imutester::ui {

class Banner;

// The Allan view's box of oversampling banners: one warning per sensor whose readings repeat
// (the verdict's words), each with the buttons that overlay the repaired curve and the
// held-noise model, and a "Why?" that explains the distortion. Hidden while it has none.
class OversamplingBanners : public QWidget {
    Q_OBJECT
public:
    explicit OversamplingBanners(QWidget* parent = nullptr);

    // Shows a banner per oversampled sensor; new banners' buttons start at showRepaired and
    // showModel. Rebuilt only when the words change, so the buttons keep their state.
    void showVerdicts(const std::vector<analysis::SensorOversampling>& sensors, bool showRepaired,
                      bool showModel);
    // The banners' texts, in order.
    [[nodiscard]] QStringList texts() const;

signals:
    // A banner's "Show repaired curve" or "Show model" button was toggled.
    void showRepairedToggled(bool show);
    void showModelToggled(bool show);

private:
    [[nodiscard]] Banner* addBanner(const QString& text, bool showRepaired, bool showModel);

    QVBoxLayout* layout_ = nullptr;
    std::vector<Banner*> banners_;
};

} // namespace imutester::ui
