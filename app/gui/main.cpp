// imutester: the desktop application's entry point: arguments and wiring only.
#include "MainWindow.h"

#include "Version.h"

#include "serial/SimulatedTransport.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QSettings>

int main(int argc, char* argv[]) {
    QApplication app(argc, argv);
    QApplication::setApplicationName(QStringLiteral("IMUTester"));
    QApplication::setOrganizationName(QStringLiteral("IMUTester"));
    QApplication::setApplicationVersion(QString::fromLatin1(imutester::kVersion));

    QCommandLineParser parser;
    parser.setApplicationDescription(
        QStringLiteral("Allan deviation workbench for inertial sensors"));
    parser.addHelpOption();
    parser.addVersionOption();
    parser.addPositionalArgument(QStringLiteral("file"),
                                 QStringLiteral("a recording or numeric text file to open"));
    const QCommandLineOption column({QStringLiteral("c"), QStringLiteral("column")},
                                    QStringLiteral("column to analyse (repeatable; default all)"),
                                    QStringLiteral("NAME"));
    const QCommandLineOption rate({QStringLiteral("r"), QStringLiteral("rate")},
                                  QStringLiteral("sample rate in Hz (default: from the header)"),
                                  QStringLiteral("HZ"));
    parser.addOption(column);
    parser.addOption(rate);
    parser.process(app);

    imutester::ui::MainWindow window;
    window.show();
    const QStringList files = parser.positionalArguments();
    if (!files.isEmpty()) {
        // A file on the command line opens without the mapping dialog, so scripts can drive it;
        // what is not given comes from the file (its sensor columns, its header's rate).
        imutester::analysis::ColumnMapping mapping;
        for (const QString& c : parser.values(column)) {
            mapping.columns.push_back(c.toStdString());
        }
        mapping.sampleRateHz = parser.isSet(rate) ? parser.value(rate).toDouble() : 0.0;
        window.openFile(files.first(), mapping);
    } else if (QSettings()
                   .value(QStringLiteral("connection/autoConnectSimulator"), true)
                   .toBool()) {
        // A newcomer sees live data within seconds, board or not.
        window.connectToPort(QString::fromLatin1(imutester::serial::kSimulatedPortName), 115200);
    }
    return QApplication::exec();
}
