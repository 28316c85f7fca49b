#include "ColumnMappingDialog.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>

#include <algorithm>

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
    preview->setMaximumHeight(200);
    return preview;
}

} // namespace

ColumnMappingDialog::ColumnMappingDialog(const io::TextTable& table,
                                         const analysis::ColumnMapping& proposal, QWidget* parent)
    : QDialog(parent) {
    setWindowTitle(tr("IMUTester \u2014 Columns of %1").arg(QString::fromStdString(table.source)));
    auto* layout = new QVBoxLayout(this);
    layout->addWidget(new QLabel(tr("%1 rows, %2 columns. Tick the columns to analyse.")
                                     .arg(static_cast<qulonglong>(table.rows))
                                     .arg(static_cast<qulonglong>(table.fileColumns.size())),
                                 this));

    // One row a column: whether to analyse it, and what it is (issue 15: the sensor and unit
    // from its name or the file's header, correctable here; they decide the banner's grouping,
    // the axes' labels and the noise terms' units).
    columns_ = new QTableWidget(static_cast<int>(table.fileColumns.size()), 3, this);
    columns_->setObjectName(QStringLiteral("mappingColumns"));
    columns_->setHorizontalHeaderLabels({tr("Column"), tr("Sensor"), tr("Unit")});
    columns_->verticalHeader()->setVisible(false);
    columns_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
    columns_->horizontalHeader()->setSectionResizeMode(1, QHeaderView::ResizeToContents);
    columns_->horizontalHeader()->setSectionResizeMode(2, QHeaderView::ResizeToContents);
    for (std::size_t k = 0; k < table.fileColumns.size(); ++k) {
        addColumnRow(table, k, proposal);
    }
    columns_->setMaximumHeight(220);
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
    if (proposal.sampleRateHz > 0.0) {
        form->addRow(QString(), new QLabel(tr("(from the file: %1, %2 Hz)")
                                               .arg(QString::fromStdString(proposal.rateOrigin))
                                               .arg(proposal.sampleRateHz),
                                           this));
    } else {
        form->addRow(QString(),
                     new QLabel(tr("The file states no rate: enter its sample rate."), this));
    }
    physical_ = new QCheckBox(tr("Physical units (g, deg/s, gauss) instead of raw counts"), this);
    physical_->setChecked(proposal.physicalUnits);
    physical_->setEnabled(analysis::isImutesterRecording(table));
    form->addRow(QString(), physical_);
    layout->addLayout(form);

    // Preview of the first rows, so a wrong column is seen before minutes of analysis.
    QTableWidget* preview = previewTable(table, this);
    layout->addWidget(preview);

    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
    buttons->button(QDialogButtonBox::Ok)->setText(tr("Analyse"));
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    if (!(proposal.sampleRateHz > 0.0)) {
        QPushButton* ok = buttons->button(QDialogButtonBox::Ok);
        ok->setEnabled(false);
        connect(rate_, &QDoubleSpinBox::valueChanged, ok, [ok] { ok->setEnabled(true); });
    }
    layout->addWidget(buttons);
    resize(560, 520);
}

// One row of the columns table: the column's name with its check box, its sensor and its unit.
void ColumnMappingDialog::addColumnRow(const io::TextTable& table, std::size_t k,
                                       const analysis::ColumnMapping& proposal) {
    const std::string& name = table.fileColumns[k];
    const int row = static_cast<int>(k);
    auto* item = new QTableWidgetItem(QString::fromStdString(name));
    const bool on =
        std::find(proposal.columns.begin(), proposal.columns.end(), name) != proposal.columns.end();
    item->setFlags((item->flags() | Qt::ItemIsUserCheckable) & ~Qt::ItemIsEditable);
    item->setCheckState(on ? Qt::Checked : Qt::Unchecked);
    columns_->setItem(row, 0, item);
    std::string unit = analysis::columnUnit(table.header, table.fileColumns, k);
    noise::Sensor sensor = analysis::columnSensor(name, unit);
    // Axes the header scales (a recording's) are in its units: not the user's to change.
    const bool scaled = analysis::headerScale(table, name) > 0.0;
    if (scaled) {
        sensor = analysis::sensorOf(name);
        unit = analysis::physicalUnit(sensor);
    }
    auto* sensorBox = new QComboBox(columns_);
    for (const noise::Sensor s : {noise::Sensor::Accelerometer, noise::Sensor::Gyroscope,
                                  noise::Sensor::Magnetometer, noise::Sensor::Other}) {
        sensorBox->addItem(sensorLabel(s), static_cast<int>(s));
    }
    sensorBox->setCurrentIndex(sensorBox->findData(static_cast<int>(sensor)));
    sensorBox->setEnabled(!scaled);
    sensorBox->setAccessibleName(tr("Sensor of %1").arg(QString::fromStdString(name)));
    columns_->setCellWidget(row, 1, sensorBox);
    // The cells under the boxes carry their text, for the accessibility tree.
    columns_->setItem(row, 1, new QTableWidgetItem(sensorBox->currentText()));
    connect(sensorBox, &QComboBox::currentTextChanged, columns_,
            [this, row](const QString& t) { columns_->item(row, 1)->setText(t); });
    auto* unitBox = new QComboBox(columns_);
    unitBox->setEditable(true);
    unitBox->addItems({QString(), QStringLiteral("deg/s"), QStringLiteral("rad/s"),
                       QStringLiteral("g"), QStringLiteral("m/s2"), QStringLiteral("gauss"),
                       QStringLiteral("uT"), QStringLiteral("counts")});
    unitBox->setCurrentText(QString::fromStdString(unit));
    unitBox->setEnabled(!scaled);
    unitBox->setAccessibleName(tr("Unit of %1").arg(QString::fromStdString(name)));
    unitBox->setToolTip(tr("The unit of the values: deg/s or rad/s (gyroscope), g or m/s2 "
                           "(accelerometer), gauss or uT (magnetometer), or any text"));
    // A unit of a sensor names the sensor.
    connect(unitBox, &QComboBox::currentTextChanged, sensorBox, [sensorBox](const QString& u) {
        const noise::Sensor s =
            analysis::columnSensor(std::string(), analysis::normaliseUnit(u.toStdString()));
        if (s != noise::Sensor::Other) {
            sensorBox->setCurrentIndex(sensorBox->findData(static_cast<int>(s)));
        }
    });
    columns_->setCellWidget(row, 2, unitBox);
    columns_->setItem(row, 2, new QTableWidgetItem(unitBox->currentText()));
    connect(unitBox, &QComboBox::currentTextChanged, columns_,
            [this, row](const QString& t) { columns_->item(row, 2)->setText(t); });
}

analysis::ColumnMapping ColumnMappingDialog::mapping() const {
    analysis::ColumnMapping m;
    for (int i = 0; i < columns_->rowCount(); ++i) {
        if (columns_->item(i, 0)->checkState() != Qt::Checked) {
            continue;
        }
        const std::string name = columns_->item(i, 0)->text().toStdString();
        m.columns.push_back(name);
        const auto* sensorBox = static_cast<const QComboBox*>(columns_->cellWidget(i, 1));
        const auto* unitBox = static_cast<const QComboBox*>(columns_->cellWidget(i, 2));
        if (sensorBox->isEnabled()) {
            m.kinds.push_back({name, analysis::normaliseUnit(unitBox->currentText().toStdString()),
                               static_cast<noise::Sensor>(sensorBox->currentData().toInt())});
        }
    }
    m.sampleRateHz = rate_->value();
    m.physicalUnits = physical_->isChecked();
    return m;
}

} // namespace imutester::ui
