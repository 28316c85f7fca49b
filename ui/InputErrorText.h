#pragma once

#include <QString>

namespace imutester::ui {

// A reader's error ("garbage.txt:2:1: expected 2 cells, found 4") in the user's terms first,
// what it means for the file and what to do, with the reader's own line (file, line, column)
// kept after it; any other message is returned as it is.
[[nodiscard]] QString explainInputError(const QString& message);

} // namespace imutester::ui
