#include "InputErrorText.h"

#include <QFileInfo>
#include <QRegularExpression>

namespace imutester::ui {

QString explainInputError(const QString& message) {
    // "<file>:<line>:<column>: <reason>" as io::InputError writes it.
    static const QRegularExpression located(QStringLiteral("^(.*):(\\d+):(\\d+): (.*)$"));
    static const QRegularExpression cells(QStringLiteral("^expected (\\d+) cells, found (\\d+)$"));
    static const QRegularExpression number(QStringLiteral("^not a (finite )?number: '(.*)' in "
                                                          "column '(.*)'$"));
    const QRegularExpressionMatch where = located.match(message);
    QString file;
    QString line;
    QString reason = message;
    if (where.hasMatch()) {
        file = QFileInfo(where.captured(1)).fileName();
        line = where.captured(2);
        reason = where.captured(4);
    } else if (const qsizetype colon = message.indexOf(QStringLiteral(": ")); colon > 0) {
        file = QFileInfo(message.left(colon)).fileName();
        reason = message.mid(colon + 2);
    }
    QString meaning;
    if (const QRegularExpressionMatch m = cells.match(reason); m.hasMatch() && !line.isEmpty()) {
        meaning = QObject::tr("%1 is not a table this window can read: line %2 has %3 values "
                              "where the rows before it have %4. Open a text file of numbers "
                              "with the same number of columns on every line (or a recording).")
                      .arg(file, line, m.captured(2), m.captured(1));
    } else if (const QRegularExpressionMatch n = number.match(reason);
               n.hasMatch() && !line.isEmpty()) {
        meaning = QObject::tr("%1 is not a table of numbers: line %2 has \u201c%3\u201d in column "
                              "%4. Only numbers can be analysed; remove or comment out (#) such "
                              "lines.")
                      .arg(file, line, n.captured(2), n.captured(3));
    } else if (reason.startsWith(QStringLiteral("no numeric data"))) {
        meaning = QObject::tr("%1 holds no numbers to analyse (%2).").arg(file, reason);
    }
    if (meaning.isEmpty()) {
        return message;
    }
    return QObject::tr("%1 (%2)").arg(meaning, message);
}

} // namespace imutester::ui
