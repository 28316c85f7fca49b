#pragma once

#include "analysis/DataSet.h"
#include "analysis/UnitPlausibility.h"

#include <QString>

#include <optional>
#include <vector>

namespace imutester::ui {

// The column mappings the user confirmed, kept in QSettings (issue 23 item 4): one per file, by
// its absolute path (File > Open Recent opens with it, File > Open proposes it), and the last one
// of each shape of file (its column names, so a header-less file's column count) proposed for
// the next file of that shape. What is kept: the columns ticked, each column's kind, unit and
// channel name, the time column and its unit, the physical-units choice, and a rate only when
// the user typed it (the file's own rate is measured again).
class MappingMemory {
public:
    static void remember(const QString& path, const io::TextTable& table,
                         const analysis::ColumnMapping& mapping);
    // The mapping kept for path, when every column it names is still in table.
    [[nodiscard]] static std::optional<analysis::ColumnMapping> forFile(const QString& path,
                                                                        const io::TextTable& table);
    // The mapping kept for the last file of table's shape, when there is one.
    [[nodiscard]] static std::optional<analysis::ColumnMapping>
    forShape(const io::TextTable& table);
    // The units the unit check suggested and the user applied, kept in path's mapping (its
    // channels named by their channel names or columns).
    static void rememberUnits(const QString& path,
                              const std::vector<analysis::UnitSuggestion>& applied);
    // proposal (what the file says) with what remembered says on top: its columns and kinds; its
    // time column and unit for the same file (sameFile), else only when the file has none (a new
    // file's unit is its own spacing's); its rate only when the user typed it or the file gives
    // none.
    [[nodiscard]] static analysis::ColumnMapping merged(const analysis::ColumnMapping& proposal,
                                                        const analysis::ColumnMapping& remembered,
                                                        bool sameFile);
};

} // namespace imutester::ui
