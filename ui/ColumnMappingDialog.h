#pragma once

#include "analysis/DataSet.h"

#include <QDialog>

class QCheckBox;
class QDoubleSpinBox;
class QTableWidget;

namespace imutester::ui {

// Asks which columns of a text file are channels, what sensor and unit each is, at which sample
// rate and, for a recording, whether to show physical units or raw counts. Shows the first rows
// as a preview.
class ColumnMappingDialog : public QDialog {
    Q_OBJECT
public:
    ColumnMappingDialog(const io::TextTable& table, const analysis::ColumnMapping& proposal,
                        QWidget* parent = nullptr);

    [[nodiscard]] analysis::ColumnMapping mapping() const;

private:
    void addColumnRow(const io::TextTable& table, std::size_t k,
                      const analysis::ColumnMapping& proposal);

    QTableWidget* columns_ = nullptr;
    QDoubleSpinBox* rate_ = nullptr;
    QCheckBox* physical_ = nullptr;
};

} // namespace imutester::ui
