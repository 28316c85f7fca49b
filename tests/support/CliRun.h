#pragma once
// Runs imutester-cli as a user does: for the suites that test a command end to end.

#include <QByteArray>
#include <QProcess>
#include <QString>
#include <QStringList>

namespace imutester::test {

struct CliRun {
    int status = -1; // the exit status; -1 when the process crashed or did not finish in time
    QByteArray out;
    QByteArray err;
};

// Runs IMUTESTER_BIN_DIR/imutester-cli with args and waits up to timeoutMs (then kills it).
inline CliRun runCli(const QStringList& args, int timeoutMs = 120000) {
    QProcess p;
    p.start(QStringLiteral(IMUTESTER_BIN_DIR "/imutester-cli"), args);
    CliRun r;
    if (!p.waitForFinished(timeoutMs)) {
        p.kill();
        p.waitForFinished();
        r.err = p.readAllStandardError();
        return r;
    }
    r.status = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    r.out = p.readAllStandardOutput();
    r.err = p.readAllStandardError();
    return r;
}

} // namespace imutester::test
