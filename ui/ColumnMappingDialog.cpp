#include "ColumnMappingDialog.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QTableWidget>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace imutester::ui {
namespace {

QString sensorLabel(noise::Sensor sensor) {
    switch (sensor) {
    case noise::Sensor::Accelerometer:
        return QObject::tr("Accelerometer");
    case noise::Sensor::Gyroscope:
        return QObject::tr("Gyroscope");
    case noise::Sensor::Magnetometer:
        return QObject::tr("Magnetometer");
    case noise::Sensor::Other:
        break;
    }
    return QObject::tr("Other");
}

enum Column { kName, kKind, kUnit, kChannel };

// The units offered for a sensor's values and for a time column's.
const QStringList& sensorUnits() {
    static const QStringList units{QString(),
                                   QStringLiteral("deg/s"),
                                   QStringLiteral("rad/s"),
                                   QStringLiteral("g"),
                                   QStringLiteral("m/s2"),
                                   QStringLiteral("mg"),
                                   QStringLiteral("gauss"),
                                   QStringLiteral("uT"),
                                   QStringLiteral("mG"),
                                   QStringLiteral("nT"),
                                   QStringLiteral("counts")};
    return units;
}
const QStringList& timeUnits() {
    static const QStringList units{QStringLiteral("s"), QStringLiteral("ms"), QStringLiteral("us"),
                                   QStringLiteral("ns")};
    return units;
}

QString timeUnitName(double toSeconds) {
    for (const QString& u : timeUnits()) {
        if (std::fabs(analysis::timeUnitToSeconds(u.toStdString()) - toSeconds) <=
            1e-6 * toSeconds) {
            return u;
        }
    }
    return QStringLiteral("s");
}

// The first rows of the table as a read-only preview.
QTableWidget* previewTable(const io::TextTable& table, QWidget* parent) {
    const int previewRows = static_cast<int>(std::min<std::size_t>(table.rows, 6));
    auto* preview = new QTableWidget(previewRows, static_cast<int>(table.columns.size()), parent);
    QStringList headers;
    for (const std::string& n : table.names) {
        headers << QString::fromStdString(n);
    }
    preview->setHorizontalHeaderLabels(headers);
    for (int c = 0; c < preview->columnCount(); ++c) {
        for (int r = 0; r < previewRows; ++r) {
            preview->setItem(
                r, c,
                new QTableWidgetItem(QString::number(
                    table.columns[static_cast<std::size_t>(c)][static_cast<std::size_t>(r)], 'g',
                    8)));
        }
    }
    preview->setEditTriggers(QAbstractItemView::NoEditTriggers);
    preview->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    preview->setMaximumHeight(170);
    return preview;
}

} // namespace

ColumnMappingDialog::ColumnMappingDialog(const io::TextTable& table,
                                         const analysis::ColumnMapping& proposal, QWidget* parent)
    : QDialog(parent)
    , proposal_(proposal) {
    setWindowTitle(tr("IMUTester \u2014 Columns of %1").arg(QString::fromStdString(table.source)));
    auto* layout = new QVBoxLayout(this);
    layout->addWidget(new QLabel(tr("%1 rows, %2 columns. Tick the columns to analyse.")
                                     .arg(static_cast<qulonglong>(table.rows))
                                     .arg(static_cast<qulonglong>(table.fileColumns.size())),
                                 this));
    for (const std::string& name : table.fileColumns) {
        const auto at = std::find(table.names.begin(), table.names.end(), name);
        preview_.push_back(at == table.names.end()
                               ? std::vector<double>{}
                               : table.columns[static_cast<std::size_t>(at - table.names.begin())]);
    }

    // One row a column: whether to analyse it, and what it is (issue 15: the sensor and unit
    // from its name or the file's header, correctable here; they decide the banner's grouping,
    // the axes' labels and the noise terms' units; issue 23: or the time of the rows).
    columns_ = new QTableWidget(static_cast<int>(table.fileColumns.size()), 4, this);
    columns_->setObjectName(QStringLiteral("mappingColumns"));
    columns_->setHorizontalHeaderLabels({tr("Column"), tr("Kind"), tr("Unit"), tr("Channel")});
    columns_->verticalHeader()->setVisible(false);
    columns_->horizontalHeader()->setSectionResizeMode(kName, QHeaderView::Stretch);
    for (const int c : {kKind, kUnit, kChannel}) {
        columns_->horizontalHeader()->setSectionResizeMode(c, QHeaderView::ResizeToContents);
    }
    for (std::size_t k = 0; k < table.fileColumns.size(); ++k) {
        addColumnRow(table, k, proposal);
    }
    connect(columns_, &QTableWidget::itemChanged, this, [this](QTableWidgetItem* changed) {
        if (changed->column() == kName) {
            updateNames();
        }
    });
    // Up to seven rows (t wx wy wz ax ay az) without a scroll bar.
    columns_->setMinimumHeight(columns_->verticalHeader()->defaultSectionSize() *
                                   std::min(columns_->rowCount(), 7) +
                               columns_->horizontalHeader()->sizeHint().height() + 4);
    columns_->setMaximumHeight(std::max(260, columns_->minimumHeight()));
    layout->addWidget(columns_);

    auto* form = new QFormLayout;
    rate_ = new QDoubleSpinBox(this);
    rate_->setObjectName(QStringLiteral("mappingRate"));
    rate_->setDecimals(4);
    rate_->setRange(1e-4, 1e7);
    rate_->setSuffix(tr(" Hz"));
    rate_->setValue(proposal.sampleRateHz);
    form->addRow(tr("Sample rate:"), rate_);
    // Where the proposed rate comes from; none known: the user must say (OK waits for it).
    rateOrigin_ = new QLabel(this);
    rateOrigin_->setObjectName(QStringLiteral("mappingRateOrigin"));
    rateOrigin_->setText(proposal.sampleRateHz > 0.0
                             ? tr("(from the file: %1, %2 Hz)")
                                   .arg(QString::fromStdString(proposal.rateOrigin))
                                   .arg(proposal.sampleRateHz)
                             : tr("The file states no rate: enter its sample rate, or mark its "
                                  "time column."));
    form->addRow(QString(), rateOrigin_);
    physical_ = new QCheckBox(tr("Physical units (g, deg/s, gauss) instead of raw counts"), this);
    physical_->setChecked(proposal.physicalUnits);
    physical_->setEnabled(analysis::isImutesterRecording(table));
    form->addRow(QString(), physical_);
    layout->addLayout(form);

    // Preview of the first rows, so a wrong column is seen before minutes of analysis.
    QTableWidget* preview = previewTable(table, this);
    layout->addWidget(preview);

    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
    ok_ = buttons->button(QDialogButtonBox::Ok);
    ok_->setText(tr("Analyse"));
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    ok_->setEnabled(proposal.sampleRateHz > 0.0);
    connect(rate_, &QDoubleSpinBox::valueChanged, this, [this] {
        rateTyped_ = true;
        ok_->setEnabled(true);
        rateOrigin_->setText(tr("(entered)"));
    });
    layout->addWidget(buttons);
    updateNames();
    resize(620, 540);
}

// One row of the columns table: the column's name with its check box, its kind (a sensor or the
// time), its unit and the channel's name.
void ColumnMappingDialog::addColumnRow(const io::TextTable& table, std::size_t k,
                                       const analysis::ColumnMapping& proposal) {
    const std::string& name = table.fileColumns[k];
    const int row = static_cast<int>(k);
    auto* item = new QTableWidgetItem(QString::fromStdString(name));
    const bool on =
        std::find(proposal.columns.begin(), proposal.columns.end(), name) != proposal.columns.end();
    item->setFlags((item->flags() | Qt::ItemIsUserCheckable) & ~Qt::ItemIsEditable);
    item->setCheckState(on ? Qt::Checked : Qt::Unchecked);
    columns_->setItem(row, kName, item);
    std::string unit = analysis::columnUnit(table.header, table.fileColumns, k);
    noise::Sensor sensor = analysis::columnSensor(name, unit);
    const auto given = std::find_if(proposal.kinds.begin(), proposal.kinds.end(),
                                    [&](const auto& kind) { return kind.column == name; });
    if (given != proposal.kinds.end()) {
        sensor = given->sensor;
        unit = given->unit;
    }
    // Axes the header scales (a recording's) are in its units: not the user's to change.
    const bool scaled = analysis::headerScale(table, name) > 0.0;
    if (scaled) {
        sensor = analysis::sensorOf(name);
        unit = analysis::physicalUnit(sensor);
    }
    const bool isTime = !proposal.timeColumn.empty() && proposal.timeColumn == name;
    auto* kindBox = new QComboBox(columns_);
    for (const noise::Sensor s : {noise::Sensor::Accelerometer, noise::Sensor::Gyroscope,
                                  noise::Sensor::Magnetometer, noise::Sensor::Other}) {
        kindBox->addItem(sensorLabel(s), static_cast<int>(s));
    }
    kindBox->addItem(tr("Time"), kTimeKind);
    kindBox->setCurrentIndex(kindBox->findData(isTime ? kTimeKind : static_cast<int>(sensor)));
    kindBox->setEnabled(!scaled);
    kindBox->setAccessibleName(tr("Kind of %1").arg(QString::fromStdString(name)));
    columns_->setCellWidget(row, kKind, kindBox);
    // The cells under the boxes carry their text, for the accessibility tree.
    columns_->setItem(row, kKind, new QTableWidgetItem(kindBox->currentText()));
    auto* unitBox = new QComboBox(columns_);
    unitBox->setEditable(true);
    unitBox->addItems(isTime ? timeUnits() : sensorUnits());
    unitBox->setCurrentText(isTime ? timeUnitName(proposal.timeToSeconds)
                                   : QString::fromStdString(unit));
    unitBox->setEnabled(!scaled);
    unitBox->setAccessibleName(tr("Unit of %1").arg(QString::fromStdString(name)));
    unitBox->setToolTip(tr("The unit of the values: deg/s or rad/s (gyroscope), g, m/s2 or mg "
                           "(accelerometer), gauss, uT, mG or nT (magnetometer), s, ms, us or ns "
                           "(time), or any text"));
    columns_->setCellWidget(row, kUnit, unitBox);
    columns_->setItem(row, kUnit, new QTableWidgetItem(unitBox->currentText()));
    columns_->setItem(row, kChannel, new QTableWidgetItem);
    columns_->item(row, kChannel)->setFlags(Qt::ItemIsEnabled);
    connect(kindBox, &QComboBox::currentIndexChanged, this, [this, row] { kindChanged(row); });
    connect(unitBox, &QComboBox::currentTextChanged, this, [this, row, kindBox](const QString& u) {
        columns_->item(row, kUnit)->setText(u);
        if (kindBox->currentData().toInt() == kTimeKind) {
            updateRateFromTime();
            return;
        }
        // A unit of a sensor names the sensor.
        const noise::Sensor s = analysis::columnSensor(
            std::string(), analysis::knownUnit(analysis::normaliseUnit(u.toStdString())).unit);
        if (s != noise::Sensor::Other) {
            kindBox->setCurrentIndex(kindBox->findData(static_cast<int>(s)));
        }
    });
}

int ColumnMappingDialog::timeRow() const {
    for (int i = 0; i < columns_->rowCount(); ++i) {
        if (static_cast<const QComboBox*>(columns_->cellWidget(i, kKind))->currentData().toInt() ==
            kTimeKind) {
            return i;
        }
    }
    return -1;
}

void ColumnMappingDialog::kindChanged(int row) {
    auto* kindBox = static_cast<QComboBox*>(columns_->cellWidget(row, kKind));
    auto* unitBox = static_cast<QComboBox*>(columns_->cellWidget(row, kUnit));
    columns_->item(row, kKind)->setText(kindBox->currentText());
    const bool isTime = kindBox->currentData().toInt() == kTimeKind;
    const bool wasTime = unitBox->findText(QStringLiteral("ns")) >= 0;
    if (isTime != wasTime) {
        const QSignalBlocker block(unitBox);
        unitBox->clear();
        unitBox->addItems(isTime ? timeUnits() : sensorUnits());
        unitBox->setCurrentIndex(0);
        columns_->item(row, kUnit)->setText(unitBox->currentText());
    }
    if (isTime) {
        // One column times the rows, and it is no channel.
        columns_->item(row, kName)->setCheckState(Qt::Unchecked);
        for (int i = 0; i < columns_->rowCount(); ++i) {
            auto* other = static_cast<QComboBox*>(columns_->cellWidget(i, kKind));
            if (i != row && other->currentData().toInt() == kTimeKind) {
                other->setCurrentIndex(other->findData(static_cast<int>(noise::Sensor::Other)));
            }
        }
        updateRateFromTime();
    }
    updateNames();
}

void ColumnMappingDialog::updateNames() {
    const analysis::ColumnMapping m = mapping();
    std::vector<analysis::ColumnMapping::ColumnKind> kinds = m.kinds;
    for (auto& kind : kinds) {
        kind.name.clear(); // the names follow the kinds
    }
    std::vector<std::string> order;
    for (int i = 0; i < columns_->rowCount(); ++i) {
        order.push_back(columns_->item(i, kName)->text().toStdString());
    }
    analysis::nameChannels(order, kinds);
    for (int i = 0; i < columns_->rowCount(); ++i) {
        const auto kind = std::find_if(kinds.begin(), kinds.end(),
                                       [&](const auto& k) { return k.column == order[i]; });
        const bool time = i == timeRow();
        const QString name = time ? tr("(time)")
                             : kind != kinds.end() && !kind->name.empty()
                                 ? QString::fromStdString(kind->name)
                                 : QString::fromStdString(order[i]);
        QTableWidgetItem* cell = columns_->item(i, kChannel);
        if (cell != nullptr && cell->text() != name) {
            const QSignalBlocker block(columns_);
            cell->setText(name);
        }
    }
}

void ColumnMappingDialog::updateRateFromTime() {
    const int row = timeRow();
    if (row < 0 || rateTyped_) {
        return;
    }
    const QString unit =
        static_cast<const QComboBox*>(columns_->cellWidget(row, kUnit))->currentText();
    const double toSeconds = analysis::timeUnitToSeconds(unit.toStdString());
    std::vector<double> intervals;
    const std::vector<double>& t = preview_[static_cast<std::size_t>(row)];
    for (std::size_t i = 1; i < t.size(); ++i) {
        intervals.push_back((t[i] - t[i - 1]) * toSeconds);
    }
    std::sort(intervals.begin(), intervals.end());
    if (intervals.empty() || !(intervals[intervals.size() / 2] > 0.0)) {
        rateOrigin_->setText(tr("Column %1 does not increase: it cannot time the rows.")
                                 .arg(columns_->item(row, kName)->text()));
        return;
    }
    {
        const QSignalBlocker block(rate_);
        rate_->setValue(1.0 / intervals[intervals.size() / 2]);
    }
    ok_->setEnabled(true);
    rateOrigin_->setText(tr("(from time column %1 in %2; measured over all rows on Analyse)")
                             .arg(columns_->item(row, kName)->text(), unit));
}

analysis::ColumnMapping ColumnMappingDialog::mapping() const {
    analysis::ColumnMapping m;
    for (int i = 0; i < columns_->rowCount(); ++i) {
        const std::string name = columns_->item(i, kName)->text().toStdString();
        const auto* kindBox = static_cast<const QComboBox*>(columns_->cellWidget(i, kKind));
        const auto* unitBox = static_cast<const QComboBox*>(columns_->cellWidget(i, kUnit));
        if (kindBox == nullptr || unitBox == nullptr) {
            continue; // a row still being built
        }
        const std::string unit = analysis::normaliseUnit(unitBox->currentText().toStdString());
        if (kindBox->currentData().toInt() == kTimeKind) {
            m.timeColumn = name;
            m.timeToSeconds = analysis::timeUnitToSeconds(unit);
            continue;
        }
        if (columns_->item(i, kName)->checkState() == Qt::Checked) {
            m.columns.push_back(name);
        }
        if (kindBox->isEnabled()) {
            analysis::ColumnMapping::ColumnKind kind{
                name, unit, static_cast<noise::Sensor>(kindBox->currentData().toInt())};
            const QTableWidgetItem* channel = columns_->item(i, kChannel);
            if (channel != nullptr && !channel->text().isEmpty() &&
                channel->text().toStdString() != name) {
                kind.name = channel->text().toStdString();
            }
            m.kinds.push_back(std::move(kind));
        }
    }
    m.sampleRateHz = rate_ != nullptr ? rate_->value() : 0.0;
    m.physicalUnits = physical_ == nullptr || physical_->isChecked();
    if (!rateTyped_ && m.timeColumn == proposal_.timeColumn &&
        m.timeToSeconds == proposal_.timeToSeconds && proposal_.sampleRateHz > 0.0) {
        m.rateOrigin = proposal_.rateOrigin;
    } else if (!rateTyped_ && !m.timeColumn.empty()) {
        m.rateOrigin = "time column " + m.timeColumn;
    } else {
        m.rateOrigin = "the mapping dialog";
    }
    return m;
}

} // namespace imutester::ui
