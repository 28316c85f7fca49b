#pragma once

#include "analysis/AllanJob.h"

#include <QTabWidget>

class QTableWidget;

namespace imutester::ui {

// The tables under the Allan plot, a tab each: the readouts the seed paper discusses (samples,
// leftmost point, minimum, tau at the minimum) and the IEEE Std 952 noise terms of each channel,
// in the datasheet's units, an unresolved term as its upper limit.
class NoiseTermsTable : public QTabWidget {
    Q_OBJECT
public:
    explicit NoiseTermsTable(QWidget* parent = nullptr);

    // Fills both tables from result, a row per channel.
    void showResult(const analysis::AllanJobResult& result);
    // The noise-terms table's cell text (column 0 the channel, 1..5 Q N B K R); "" for none.
    [[nodiscard]] QString termText(int row, int column) const;
    // True when the tab at index is the noise terms.
    [[nodiscard]] bool isTermsTab(int index) const;
    // The height that shows every row of the noise terms, the tab bar, header and scroll bar
    // included.
    [[nodiscard]] int termsHeight() const;

private:
    NoiseTermsTable(QWidget* parent, QTableWidget* readouts);
    void showTerms(const analysis::AllanJobResult& result);
    void showReadouts(const analysis::AllanJobResult& result);

    QTableWidget* readouts_ = nullptr;
    QTableWidget* terms_ = nullptr;
};

} // namespace imutester::ui
