#include "NoiseTermsTable.h"

#include "AllanText.h"
#include "NoiseTermText.h"

#include "noise/NoiseUnits.h"

#include <QHeaderView>
#include <QScrollBar>
#include <QTabBar>
#include <QTableWidget>

#include <algorithm>

namespace imutester::ui {
namespace {

// The item at (row, column) showing text, its colour, tooltip and accessible text back to the
// defaults. Updated in place, never replaced nor its row removed: a screen reader (AT-SPI) holds
// the accessible interfaces of the cells it walked, and a cell deleted under it crashed the
// window a few seconds after connecting (issue 23 item 1, "QAccessibleTable::child: Invalid
// index"). Only a change of the row count removes or inserts rows, with the accessibility
// events QTableWidget sends for them.
QTableWidgetItem* updateCell(QTableWidget& table, int row, int column, const QString& text) {
    QTableWidgetItem* item = table.item(row, column);
    if (item == nullptr) {
        item = new QTableWidgetItem(text);
        table.setItem(row, column, item);
        return item;
    }
    if (item->text() != text) {
        item->setText(text);
    }
    for (const int role :
         {int(Qt::ForegroundRole), int(Qt::ToolTipRole), int(Qt::AccessibleTextRole)}) {
        if (item->data(role).isValid()) {
            item->setData(role, QVariant());
        }
    }
    return item;
}

} // namespace

// The readouts are made before the tab widget (the argument is evaluated before the delegated
// constructor runs): the keyboard's tab order follows the order widgets are made in, and it
// stays readouts, tabs, noise terms, as it was when the view made the three itself.
NoiseTermsTable::NoiseTermsTable(QWidget* parent)
    : NoiseTermsTable(parent, new QTableWidget(0, 7, parent)) {}

NoiseTermsTable::NoiseTermsTable(QWidget* parent, QTableWidget* readouts)
    : QTabWidget(parent)
    , readouts_(readouts) {
    setObjectName(QStringLiteral("allanTables"));
    readouts_->setObjectName(QStringLiteral("allanReadouts"));
    readouts_->setHorizontalHeaderLabels({tr("Channel"), tr("Samples"), tr("Leftmost \u03c4 (s)"),
                                          tr("Leftmost \u03c3"), tr("Minimum \u03c3"),
                                          tr("\u03c4 at minimum (s)"), tr("Unit")});
    readouts_->verticalHeader()->setVisible(false);
    readouts_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    readouts_->horizontalHeader()->setStretchLastSection(true);
    readouts_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    readouts_->setAccessibleName(tr("Allan readouts"));
    addTab(readouts_, tr("Readouts"));
    terms_ = new QTableWidget(0, 6, this);
    terms_->setObjectName(QStringLiteral("noiseTerms"));
    // Two-line headers sized to their contents: a narrow pane scrolls rather than cutting a
    // header or a value (issue 15).
    terms_->setHorizontalHeaderLabels({tr("Channel"), tr("Q\nquantization"), tr("N\nwhite noise"),
                                       tr("B\nbias instability"), tr("K\nrate random walk"),
                                       tr("R\nrate ramp")});
    terms_->verticalHeader()->setVisible(false);
    terms_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    terms_->setHorizontalScrollMode(QAbstractItemView::ScrollPerPixel);
    terms_->setWordWrap(false);
    terms_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    terms_->setAccessibleName(tr("Noise terms"));
    terms_->setToolTip(tr("IEEE Std 952 noise terms fitted to the overlapping Allan variance "
                          "(68 % uncertainty; an unresolved term shows its 97.7 % upper limit)"));
    addTab(terms_, tr("Noise terms (IEEE 952)"));
}

void NoiseTermsTable::showResult(const analysis::AllanJobResult& result) {
    showTerms(result);
    showReadouts(result);
}

QString NoiseTermsTable::termText(int row, int column) const {
    const QTableWidgetItem* item = terms_->item(row, column);
    return item != nullptr ? item->text() : QString();
}

bool NoiseTermsTable::isTermsTab(int index) const {
    return widget(index) == terms_;
}

int NoiseTermsTable::termsHeight() const {
    int height = tabBar()->sizeHint().height() + terms_->horizontalHeader()->height() +
                 terms_->horizontalScrollBar()->sizeHint().height() + 8;
    for (int r = 0; r < terms_->rowCount(); ++r) {
        height += terms_->rowHeight(r);
    }
    return height;
}

void NoiseTermsTable::showTerms(const analysis::AllanJobResult& result) {
    terms_->setRowCount(static_cast<int>(result.channels.size()));
    // Channels whose sensor repeats readings: their terms describe the poller, not the sensor.
    QStringList oversampled;
    for (const analysis::SensorOversampling& s : result.sensors) {
        for (const analysis::SensorOversampling::Overlay& o : s.overlays) {
            if (s.oversampled) {
                oversampled << QString::fromStdString(o.channel);
            }
        }
    }
    int row = 0;
    for (const analysis::AllanChannelResult& ch : result.channels) {
        const QString name = QString::fromStdString(ch.name);
        QTableWidgetItem* nameItem = updateCell(*terms_, row, 0, name);
        if (oversampled.contains(name)) {
            // Short, so the five terms keep the width; the tooltip and the banner say why.
            nameItem->setText(tr("%1 \u26a0").arg(name));
            nameItem->setData(Qt::AccessibleTextRole, tr("%1, repeated readings").arg(name));
            nameItem->setForeground(QColor(0xd9, 0x7a, 0x00));
            nameItem->setToolTip(tr("Most readings of %1 repeat the previous one (see the banner): "
                                    "these terms describe the polling, not the sensor.")
                                     .arg(name));
        }
        if (!ch.fit) {
            updateCell(*terms_, row, 1, QString::fromStdString(ch.fitError));
            for (int column = 2; column < terms_->columnCount(); ++column) {
                updateCell(*terms_, row, column, QString());
            }
            ++row;
            continue;
        }
        // Units: the datasheet form for a known sensor unit, else the rate unit's own form.
        const std::optional<noise::RateUnit> unit = noise::parseRateUnit(ch.unit);
        int column = 1;
        for (const noise::NoiseTerm term : noise::kNoiseTerms) {
            const noise::TermEstimate& t = (*ch.fit)[term];
            QString unitText;
            double factor = 1.0;
            if (unit) {
                const noise::TermUnits u = noise::termUnits(noise::sensorOf(*unit), *unit, term);
                unitText = displayUnit(u.primary.unit);
                factor = u.primary.factor;
            } else {
                const QString base =
                    ch.unit.empty() ? tr("(unit)") : QString::fromStdString(ch.unit);
                static const char* const suffix[] = {"\u00b7s", "/\u221aHz", "", "/\u221as", "/s"};
                unitText = base + QString::fromUtf8(suffix[noise::termIndex(term)]);
            }
            QString text;
            if (t.resolved) {
                text =
                    tr("%1 %2").arg(formatEstimate(t.value * factor, t.sigma * factor), unitText);
            } else {
                // "<", not "below": five columns fit a 1600 px window (issue 23).
                text = tr("< %1 %2").arg(formatValue3(t.upperLimit * factor), unitText);
            }
            QTableWidgetItem* item = updateCell(*terms_, row, column++, text);
            if (!t.resolved) {
                item->setData(Qt::AccessibleTextRole,
                              tr("below %1 %2").arg(formatValue3(t.upperLimit * factor), unitText));
            }
            if (!t.resolved) {
                item->setForeground(palette().color(QPalette::PlaceholderText));
                item->setToolTip(tr("Not resolved: below two standard errors; the 97.7 % upper "
                                    "limit is shown"));
            }
        }
        ++row;
    }
}

void NoiseTermsTable::showReadouts(const analysis::AllanJobResult& result) {
    readouts_->setRowCount(static_cast<int>(result.channels.size()));
    int row = 0;
    for (const analysis::AllanChannelResult& ch : result.channels) {
        auto set = [&](int column, const QString& text) {
            (void)updateCell(*readouts_, row, column, text);
        };
        set(0, QString::fromStdString(ch.name));
        set(1, QString::number(static_cast<qulonglong>(ch.deviation.samples)));
        set(6, QString::fromStdString(ch.unit));
        const auto& pts = ch.deviation.points;
        if (!ch.error.empty() || pts.empty()) {
            set(2, tr("(not enough samples)"));
            for (const int column : {3, 4, 5}) {
                set(column, QString());
            }
            ++row;
            continue;
        }
        const auto minIt = std::min_element(
            pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.dev < b.dev; });
        set(2, formatValue4(pts.front().tau));
        set(3, formatValue4(pts.front().dev));
        set(4, formatValue4(minIt->dev));
        set(5, formatValue4(minIt->tau));
        ++row;
    }
}

} // namespace imutester::ui
