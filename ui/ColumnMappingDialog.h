#pragma once

#include "analysis/DataSet.h"

#include <QDialog>

class QCheckBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QTableWidget;

namespace imutester::ui {

// Asks which columns of a text file are channels, what each is (a sensor and its unit, or the
// time of the rows and its unit), at which sample rate and, for a recording, whether to show
// physical units or raw counts. The channels are named by their kinds (issue 23: gx gy gz for a
// header-less file's columns 2 3 4). Shows the first rows as a preview.
class ColumnMappingDialog : public QDialog {
    Q_OBJECT
public:
    // The kind box's value for the time column (the others hold a noise::Sensor).
    static constexpr int kTimeKind = -1;

    ColumnMappingDialog(const io::TextTable& table, const analysis::ColumnMapping& proposal,
                        QWidget* parent = nullptr);

    [[nodiscard]] analysis::ColumnMapping mapping() const;

private:
    void addColumnRow(const io::TextTable& table, std::size_t k,
                      const analysis::ColumnMapping& proposal);
    // A row's kind changed: its units, the one time column, the rate and the channel names.
    void kindChanged(int row);
    // The channel names of the rows as their kinds name them.
    void updateNames();
    // The rate from the time column over the preview rows, unless the user typed one.
    void updateRateFromTime();
    [[nodiscard]] int timeRow() const;

    QTableWidget* columns_ = nullptr;
    QDoubleSpinBox* rate_ = nullptr;
    QLabel* rateOrigin_ = nullptr;
    QCheckBox* physical_ = nullptr;
    QPushButton* ok_ = nullptr;
    std::vector<std::vector<double>> preview_; // the first rows of each file column
    analysis::ColumnMapping proposal_;
    bool rateTyped_ = false; // the user entered the rate: the time column no longer sets it
};

} // namespace imutester::ui
