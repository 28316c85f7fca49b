#include "MappingMemory.h"

#include <QFileInfo>
#include <QSettings>
#include <QStringList>
#include <QVariantList>
#include <QVariantMap>

#include <algorithm>

namespace imutester::ui {
namespace {

const QString kByFile = QStringLiteral("mappings/byFile");
const QString kByShape = QStringLiteral("mappings/byShape");
const QString kTypedRate = QStringLiteral("the mapping dialog");
// Files remembered at most; beyond, the first in path order go (a technician's files, not all).
constexpr qsizetype kMaxFiles = 200;

QString shapeOf(const io::TextTable& table) {
    QStringList names;
    for (const std::string& n : table.fileColumns) {
        names << QString::fromStdString(n);
    }
    return names.join(QChar(0x1f));
}

QVariantMap toVariant(const analysis::ColumnMapping& m) {
    QVariantMap v;
    QStringList columns;
    for (const std::string& c : m.columns) {
        columns << QString::fromStdString(c);
    }
    v[QStringLiteral("columns")] = columns;
    QVariantList kinds;
    for (const auto& k : m.kinds) {
        kinds << QVariantMap{{QStringLiteral("column"), QString::fromStdString(k.column)},
                             {QStringLiteral("unit"), QString::fromStdString(k.unit)},
                             {QStringLiteral("sensor"), static_cast<int>(k.sensor)},
                             {QStringLiteral("scale"), k.scale},
                             {QStringLiteral("name"), QString::fromStdString(k.name)}};
    }
    v[QStringLiteral("kinds")] = kinds;
    v[QStringLiteral("time")] = QString::fromStdString(m.timeColumn);
    v[QStringLiteral("timeToSeconds")] = m.timeToSeconds;
    v[QStringLiteral("physical")] = m.physicalUnits;
    if (QString::fromStdString(m.rateOrigin) == kTypedRate) {
        v[QStringLiteral("rate")] = m.sampleRateHz;
    }
    return v;
}

analysis::ColumnMapping fromVariant(const QVariantMap& v) {
    analysis::ColumnMapping m;
    for (const QString& c : v.value(QStringLiteral("columns")).toStringList()) {
        m.columns.push_back(c.toStdString());
    }
    for (const QVariant& item : v.value(QStringLiteral("kinds")).toList()) {
        const QVariantMap k = item.toMap();
        analysis::ColumnMapping::ColumnKind kind;
        kind.column = k.value(QStringLiteral("column")).toString().toStdString();
        kind.unit = k.value(QStringLiteral("unit")).toString().toStdString();
        kind.sensor = static_cast<noise::Sensor>(std::clamp(
            k.value(QStringLiteral("sensor")).toInt(), 0, static_cast<int>(noise::Sensor::Other)));
        kind.scale = k.value(QStringLiteral("scale")).toDouble();
        kind.name = k.value(QStringLiteral("name")).toString().toStdString();
        m.kinds.push_back(std::move(kind));
    }
    m.timeColumn = v.value(QStringLiteral("time")).toString().toStdString();
    m.timeToSeconds = v.value(QStringLiteral("timeToSeconds"), 1.0).toDouble();
    m.physicalUnits = v.value(QStringLiteral("physical"), true).toBool();
    if (v.contains(QStringLiteral("rate"))) {
        m.sampleRateHz = v.value(QStringLiteral("rate")).toDouble();
        m.rateOrigin = kTypedRate.toStdString();
    }
    return m;
}

// Whether every column m names is one of table's.
bool fits(const analysis::ColumnMapping& m, const io::TextTable& table) {
    const auto known = [&](const std::string& c) {
        return std::find(table.fileColumns.begin(), table.fileColumns.end(), c) !=
               table.fileColumns.end();
    };
    return !m.columns.empty() && std::all_of(m.columns.begin(), m.columns.end(), known) &&
           (m.timeColumn.empty() || known(m.timeColumn)) &&
           std::all_of(m.kinds.begin(), m.kinds.end(),
                       [&](const auto& k) { return known(k.column); });
}

QString key(const QString& path) {
    return QFileInfo(path).absoluteFilePath();
}

} // namespace

void MappingMemory::remember(const QString& path, const io::TextTable& table,
                             const analysis::ColumnMapping& mapping) {
    QSettings settings;
    QVariantMap byFile = settings.value(kByFile).toMap();
    byFile[key(path)] = toVariant(mapping);
    while (byFile.size() > kMaxFiles) {
        byFile.erase(byFile.begin());
    }
    settings.setValue(kByFile, byFile);
    QVariantMap byShape = settings.value(kByShape).toMap();
    byShape[shapeOf(table)] = toVariant(mapping);
    while (byShape.size() > kMaxFiles) {
        byShape.erase(byShape.begin());
    }
    settings.setValue(kByShape, byShape);
}

std::optional<analysis::ColumnMapping> MappingMemory::forFile(const QString& path,
                                                              const io::TextTable& table) {
    const QVariantMap byFile = QSettings().value(kByFile).toMap();
    const auto at = byFile.find(key(path));
    if (at == byFile.end()) {
        return std::nullopt;
    }
    analysis::ColumnMapping m = fromVariant(at.value().toMap());
    return fits(m, table) ? std::optional(std::move(m)) : std::nullopt;
}

std::optional<analysis::ColumnMapping> MappingMemory::forShape(const io::TextTable& table) {
    const QVariantMap byShape = QSettings().value(kByShape).toMap();
    const auto at = byShape.find(shapeOf(table));
    if (at == byShape.end()) {
        return std::nullopt;
    }
    analysis::ColumnMapping m = fromVariant(at.value().toMap());
    return fits(m, table) ? std::optional(std::move(m)) : std::nullopt;
}

void MappingMemory::rememberUnits(const QString& path,
                                  const std::vector<analysis::UnitSuggestion>& applied) {
    QSettings settings;
    QVariantMap byFile = settings.value(kByFile).toMap();
    const auto at = byFile.find(key(path));
    if (at == byFile.end()) {
        return; // a log or a live copy: no mapping of columns to keep
    }
    analysis::ColumnMapping m = fromVariant(at.value().toMap());
    for (const analysis::UnitSuggestion& s : applied) {
        if (s.factor != analysis::knownUnit(s.looksLike).factor) {
            continue; // not a unit of the file's values (deg/s converted as if rad/s)
        }
        for (auto& kind : m.kinds) {
            const std::string& channel = kind.name.empty() ? kind.column : kind.name;
            if (std::find(s.channels.begin(), s.channels.end(), channel) != s.channels.end()) {
                kind.unit = s.looksLike;
            }
        }
    }
    byFile[key(path)] = toVariant(m);
    settings.setValue(kByFile, byFile);
}

analysis::ColumnMapping MappingMemory::merged(const analysis::ColumnMapping& proposal,
                                              const analysis::ColumnMapping& remembered,
                                              bool sameFile) {
    analysis::ColumnMapping m = proposal;
    m.columns = remembered.columns;
    m.kinds = remembered.kinds;
    m.physicalUnits = remembered.physicalUnits;
    if (!remembered.timeColumn.empty() && (sameFile || proposal.timeColumn.empty())) {
        m.timeColumn = remembered.timeColumn;
        m.timeToSeconds = remembered.timeToSeconds;
    }
    if (remembered.sampleRateHz > 0.0 &&
        (remembered.rateOrigin == kTypedRate.toStdString() || !(proposal.sampleRateHz > 0.0))) {
        m.sampleRateHz = remembered.sampleRateHz;
        m.rateOrigin = remembered.rateOrigin;
        m.timeGaps = {};
    }
    return m;
}

} // namespace imutester::ui
