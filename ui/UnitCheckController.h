#pragma once

#include "analysis/UnitPlausibility.h"

#include <QFutureWatcher>
#include <QObject>
#include <QString>

#include <functional>
#include <memory>
#include <vector>

namespace imutester::ui {

class Banner;

// The units of the data on screen checked against what a sensor at rest reads (issue 23 item 5,
// analysis::checkUnits, on a worker): where they cannot be right, the window's unit banner says
// so with the unit the values look like, and its button shows the data in that unit.
class UnitCheckController : public QObject {
    Q_OBJECT
public:
    // Shows a data set again (the window's showDataSet): the data with the suggested units.
    using Presenter = std::function<void(std::shared_ptr<const analysis::DataSet>)>;

    UnitCheckController(Banner& banner, Presenter present);
    ~UnitCheckController() override; // waits for a check still running

    // The data on screen changed: hides the banner and checks it in the background.
    void check(std::shared_ptr<const analysis::DataSet> data);
    [[nodiscard]] QString bannerText() const;
    [[nodiscard]] const std::vector<analysis::UnitSuggestion>& suggestions() const noexcept {
        return suggestions_;
    }
    // Shows the data on screen in the suggested units.
    void applySuggestions();

signals:
    // The check of the data on screen is done (suggestions may be empty).
    void checked();
    // The suggested units were applied to source's channels (for the memory of its mapping).
    void applied(const QString& source, const std::vector<analysis::UnitSuggestion>& suggestions);

private:
    void finished();

    Banner& banner_;
    Presenter present_;
    QFutureWatcher<std::vector<analysis::UnitSuggestion>> watcher_;
    std::shared_ptr<const analysis::DataSet> data_;     // the data on screen
    std::shared_ptr<const analysis::DataSet> checking_; // the data being checked
    std::vector<analysis::UnitSuggestion> suggestions_;
};

} // namespace imutester::ui
