#include "LogOpenDialog.h"

#include "analysis/SourceHeader.h"
#include "logs/MessageLayout.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>

#include <algorithm>

namespace imutester::ui {
namespace {

// The selector of a field: its axis name when it has one (and no other field of the topic
// claims the same axis first), else the field itself.
std::string selectorOf(const logs::TopicInfo& topic, const std::string& field) {
    const logs::FieldMeaning m = logs::fieldMeaning(topic.type, field);
    if (m.axis.empty()) {
        return field;
    }
    for (const std::string& other : topic.fields) {
        if (other == field) {
            return m.axis;
        }
        if (logs::fieldMeaning(topic.type, other).axis == m.axis) {
            return field; // an earlier field has this axis
        }
    }
    return field;
}

// What a topic offers by default: its axes in gx..mz order, else its numeric fields.
std::vector<std::string> defaultColumns(const logs::TopicInfo& topic) {
    std::vector<std::string> out;
    for (const std::size_t j : logs::axisFields(topic.type, topic.fields)) {
        out.push_back(selectorOf(topic, topic.fields[j]));
    }
    if (out.empty()) {
        for (const std::string& f : topic.fields) {
            if (logs::isDefaultColumn(f)) {
                out.push_back(f);
            }
        }
    }
    return out;
}

QString number(double v, int precision) {
    return QString::number(v, 'g', precision);
}

QString formatTitle(logs::LogFormat format) {
    switch (format) {
    case logs::LogFormat::ULog:
        return QStringLiteral("PX4 ULog");
    case logs::LogFormat::RosBag:
        return QStringLiteral("ROS 1 bag");
    case logs::LogFormat::Mcap:
        return QStringLiteral("MCAP");
    case logs::LogFormat::Ros2Sqlite:
        return QStringLiteral("rosbag2 SQLite");
    case logs::LogFormat::TimestampCsv:
        return QStringLiteral("Timestamped CSV");
    }
    return {};
}

} // namespace

std::optional<LogSelection> proposedLogSelection(const logs::LogContents& contents) {
    const auto k = contents.proposedImuTopic();
    if (!k) {
        return std::nullopt;
    }
    LogSelection s;
    s.topic = contents.topics[*k].name;
    s.columns = defaultColumns(contents.topics[*k]);
    return s;
}

LogOpenDialog::LogOpenDialog(const logs::LogContents& contents, const LogSelection& proposal,
                             QWidget* parent)
    : QDialog(parent)
    , contents_(contents)
    , proposedColumns_(proposal.columns)
    , proposedTopic_(proposal.topic) {
    setWindowTitle(
        tr("Open %1").arg(QFileInfo(QString::fromStdString(contents.source)).fileName()));
    auto* layout = new QVBoxLayout(this);
    const std::size_t n = contents.topics.size();
    auto* intro = new QLabel(tr("%1 log with %2 %3. Pick the topic and the fields to analyse; the "
                                "IMU topic and its axes are proposed.")
                                 .arg(formatTitle(contents.format))
                                 .arg(static_cast<qulonglong>(n))
                                 .arg(n == 1 ? tr("topic") : tr("topics")),
                             this);
    intro->setWordWrap(true);
    layout->addWidget(intro);
    for (const std::string& w : contents.warnings) {
        auto* warning = new QLabel(QStringLiteral("\u26a0 ") + QString::fromStdString(w), this);
        warning->setWordWrap(true);
        layout->addWidget(warning);
    }

    topics_ = new QTableWidget(static_cast<int>(contents.topics.size()), 5, this);
    topics_->setObjectName(QStringLiteral("topics"));
    topics_->setHorizontalHeaderLabels(
        {tr("Topic"), tr("Type"), tr("Messages"), tr("Rate (Hz)"), tr("Span (s)")});
    topics_->setSelectionBehavior(QAbstractItemView::SelectRows);
    topics_->setSelectionMode(QAbstractItemView::SingleSelection);
    topics_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    topics_->verticalHeader()->hide();
    topics_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    topics_->horizontalHeader()->setStretchLastSection(true);
    topics_->setAccessibleName(tr("Topics of the log"));
    int proposedRow = -1;
    for (int row = 0; row < topics_->rowCount(); ++row) {
        const logs::TopicInfo& t = contents.topics[static_cast<std::size_t>(row)];
        QString name = QString::fromStdString(t.name);
        if (t.isImu()) {
            name += tr("  (IMU)");
        }
        QString messages = QString::number(static_cast<qulonglong>(t.messages));
        if (t.undecoded > 0) {
            messages += tr(" (+%1 undecoded)").arg(static_cast<qulonglong>(t.undecoded));
        }
        const QString cells[] = {name, QString::fromStdString(t.type), messages,
                                 number(t.rateHz(), 6), number(t.spanS(), 6)};
        for (int c = 0; c < 5; ++c) {
            auto* item = new QTableWidgetItem(cells[c]);
            if (c >= 2) {
                item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
            }
            topics_->setItem(row, c, item);
        }
        if (t.name == proposal.topic) {
            proposedRow = row;
        }
    }
    layout->addWidget(topics_, 2);

    fieldsLabel_ = new QLabel(this);
    layout->addWidget(fieldsLabel_);
    fields_ = new QTableWidget(0, 2, this);
    fields_->setObjectName(QStringLiteral("fields"));
    fields_->setAccessibleName(tr("Fields of the selected topic"));
    fields_->setHorizontalHeaderLabels({tr("Field"), tr("Unit")});
    fields_->verticalHeader()->hide();
    fields_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
    fields_->horizontalHeader()->setSectionResizeMode(1, QHeaderView::Interactive);
    fields_->setColumnWidth(1, 110); // room for "deg/s" in an editable box
    fields_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    layout->addWidget(fields_, 3);

    auto* form = new QFormLayout;
    if (contents.format == logs::LogFormat::TimestampCsv) {
        timeUnit_ = new QComboBox(this);
        timeUnit_->setObjectName(QStringLiteral("timeUnit"));
        timeUnit_->addItem(tr("Detected from the header or the spacing"), -1);
        for (const logs::TimeUnit u : {logs::TimeUnit::Nanoseconds, logs::TimeUnit::Microseconds,
                                       logs::TimeUnit::Milliseconds, logs::TimeUnit::Seconds}) {
            const std::string_view n = logs::timeUnitName(u);
            timeUnit_->addItem(QString::fromUtf8(n.data(), static_cast<qsizetype>(n.size())),
                               static_cast<int>(u));
            if (proposal.csvTimeUnit == u) {
                timeUnit_->setCurrentIndex(timeUnit_->count() - 1);
            }
        }
        form->addRow(tr("Timestamps in:"), timeUnit_);
    }
    degrees_ = new QCheckBox(tr("Show angular rates in deg/s (the file's rad/s converted)"), this);
    degrees_->setObjectName(QStringLiteral("degrees"));
    degrees_->setChecked(proposal.angularRateInDegrees);
    form->addRow(degrees_);
    layout->addLayout(form);

    buttons_ = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
    buttons_->button(QDialogButtonBox::Ok)->setText(tr("Open"));
    connect(buttons_, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons_, &QDialogButtonBox::rejected, this, &QDialog::reject);
    layout->addWidget(buttons_);

    connect(topics_, &QTableWidget::currentCellChanged, this,
            [this](int row, int, int, int) { showTopic(row); });
    connect(fields_, &QTableWidget::itemChanged, this, [this] { updateOk(); });
    topics_->setCurrentCell(proposedRow >= 0 ? proposedRow : 0, 0);
    if (topics_->rowCount() == 0) {
        showTopic(-1);
    }
    resize(720, 560);
}

void LogOpenDialog::showTopic(int row) {
    fields_->setRowCount(0);
    if (row < 0 || row >= static_cast<int>(contents_.topics.size())) {
        fieldsLabel_->setText(tr("No topic."));
        updateOk();
        return;
    }
    const logs::TopicInfo& t = contents_.topics[static_cast<std::size_t>(row)];
    const std::vector<std::string> ticked =
        t.name == proposedTopic_ ? proposedColumns_ : defaultColumns(t);
    fieldsLabel_->setText(
        t.fields.empty()
            ? tr("%1 has no numeric field this app can read.").arg(QString::fromStdString(t.name))
            : tr("Fields of %1:").arg(QString::fromStdString(t.name)));
    for (const std::string& f : t.fields) {
        const std::string selector = selectorOf(t, f);
        const logs::FieldMeaning m = logs::fieldMeaning(t.type, f);
        QString text = QString::fromStdString(f);
        if (!m.axis.empty() || !m.unit.empty()) {
            QStringList what;
            if (!m.axis.empty()) {
                what << QString::fromStdString(m.axis);
            }
            if (!m.unit.empty()) {
                what << QString::fromStdString(m.unit);
            }
            text += QStringLiteral("  \u2014  ") + what.join(QStringLiteral(", "));
        }
        const int at = fields_->rowCount();
        fields_->insertRow(at);
        auto* item = new QTableWidgetItem(text);
        item->setData(Qt::UserRole, QString::fromStdString(selector));
        item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
        const bool on = std::find(ticked.begin(), ticked.end(), selector) != ticked.end();
        item->setCheckState(on ? Qt::Checked : Qt::Unchecked);
        fields_->setItem(at, 0, item);
        addUnitBox(at, QString::fromStdString(f), QString::fromStdString(m.unit));
    }
    updateOk();
}

void LogOpenDialog::addUnitBox(int row, const QString& field, const QString& fileUnit) {
    // The file's unit first; another overrides it (a bag that says rad/s and holds deg/s).
    auto* unitBox = new QComboBox(fields_);
    unitBox->setEditable(true);
    unitBox->addItem(fileUnit);
    for (const char* u : {"rad/s", "deg/s", "m/s2", "g", "mg", "T", "uT", "gauss", "mG", "nT"}) {
        if (QLatin1String(u) != fileUnit) {
            unitBox->addItem(QLatin1String(u));
        }
    }
    unitBox->setAccessibleName(tr("Unit of %1").arg(field));
    unitBox->setToolTip(tr("The unit of the values; the file says %1")
                            .arg(fileUnit.isEmpty() ? tr("none") : fileUnit));
    fields_->setCellWidget(row, 1, unitBox);
    // The cell under the box carries its text, for the accessibility tree.
    fields_->setItem(row, 1, new QTableWidgetItem(fileUnit));
    fields_->item(row, 1)->setData(Qt::UserRole, fileUnit);
    connect(unitBox, &QComboBox::currentTextChanged, this, [this, row](const QString& t) {
        if (QTableWidgetItem* cell = fields_->item(row, 1)) {
            cell->setText(t);
        }
    });
}

void LogOpenDialog::updateOk() {
    bool any = false;
    for (int i = 0; i < fields_->rowCount() && !any; ++i) {
        any = fields_->item(i, 0)->checkState() == Qt::Checked;
    }
    buttons_->button(QDialogButtonBox::Ok)->setEnabled(any);
}

LogSelection LogOpenDialog::selection() const {
    LogSelection s;
    const int row = topics_->currentRow();
    if (row >= 0 && row < static_cast<int>(contents_.topics.size())) {
        s.topic = contents_.topics[static_cast<std::size_t>(row)].name;
    }
    for (int i = 0; i < fields_->rowCount(); ++i) {
        if (fields_->item(i, 0)->checkState() != Qt::Checked) {
            continue;
        }
        const std::string selector =
            fields_->item(i, 0)->data(Qt::UserRole).toString().toStdString();
        s.columns.push_back(selector);
        const auto* unitBox = static_cast<const QComboBox*>(fields_->cellWidget(i, 1));
        const QString fileUnit = fields_->item(i, 1)->data(Qt::UserRole).toString();
        if (unitBox != nullptr && unitBox->currentText().trimmed() != fileUnit) {
            s.units.emplace_back(
                selector, analysis::normaliseUnit(unitBox->currentText().trimmed().toStdString()));
        }
    }
    if (timeUnit_ != nullptr && timeUnit_->currentData().toInt() >= 0) {
        s.csvTimeUnit = static_cast<logs::TimeUnit>(timeUnit_->currentData().toInt());
    }
    s.angularRateInDegrees = degrees_->isChecked();
    return s;
}

} // namespace imutester::ui
