#pragma once

#include "LogOpenDialog.h"

#include "analysis/DataSet.h"
#include "logs/LogTable.h"
#include "logs/TimingQuality.h"
#include "store/TableImport.h"

#include <QFutureWatcher>
#include <QObject>
#include <QString>
#include <QStringList>
#include <QTimer>

#include <atomic>
#include <functional>
#include <memory>
#include <optional>

class QLabel;
class QMainWindow;
class QMenu;
class QProgressBar;
class QWidget;

namespace imutester::ui {

// Opening files and logs: imports them in the background (a cached store, progress and Cancel
// in the status bar), asks for the column mapping or the log's topic, and produces the
// analysis::DataSet the window shows. Keeps the recent files and the folder last used.
class FileOpener : public QObject {
    Q_OBJECT
public:
    // Shows an opened data set. Called inside the opener's error handling: what it throws is
    // shown as an error (failed), and the file does not count as opened.
    using Presenter = std::function<void(std::shared_ptr<const analysis::DataSet>)>;

    // window: the dialogs' parent and the status bar's owner.
    FileOpener(QMainWindow& window, Presenter present);
    ~FileOpener() override; // waits for a loading worker still running

    // Opens a file in the background; asks for the column mapping unless one is given. A log
    // (logs::isLogFile) goes to openLog.
    void openFile(const QString& path,
                  std::optional<analysis::ColumnMapping> mapping = std::nullopt);
    // Opens a log's topic: lists its topics in the background and asks which topic and fields
    // unless a selection is given, then reads them in the background.
    void openLog(const QString& path, std::optional<LogSelection> selection = std::nullopt);
    // Asks for a file (starting in the folder last used) and opens it.
    void openDialog();
    // Where opened files' stores are cached, and how many threads parse.
    void setImportOptions(const store::ImportOptions& options) { importOptions_ = options; }
    [[nodiscard]] bool isOpening() const { return loader_.isRunning(); }

    // The menu that lists the recent files (kept up to date from now on).
    void setRecentMenu(QMenu* menu);
    [[nodiscard]] static QStringList recentFiles();
    // The folder a file was last opened from or saved to (the dialogs start there).
    [[nodiscard]] static QString lastFolder();
    static void rememberFolder(const QString& path);

signals:
    // A file is being opened: errors shown before are stale.
    void opening(const QString& path);
    // Opening failed (or was refused); the message to show.
    void failed(const QString& message);
    // A log's timestamps as measured while it was read (after its data set was presented).
    void logTimingRead(const QString& source, const logs::TimingQuality& quality);
    // The file is on screen and in the recent files.
    void opened(const QString& path);

private:
    struct LoadResult {
        std::optional<store::ImportedTable> imported;
        // What the file proposes (analysis::defaultMapping), measured on the loading worker.
        std::optional<analysis::ColumnMapping> proposal;
        // A log: its topics (listing, before the topic picker), or the selected topic in
        // imported and the timing of its timestamps.
        std::shared_ptr<const logs::LogContents> contents;
        bool fromLog = false;
        std::optional<logs::TimingQuality> logTiming;
        QString error;
        bool cancelled = false;
    };

    void startLoading(const QString& path, std::function<LoadResult()> work);
    // Whether a file is being opened (then says so, naming path, which waits).
    bool refuseWhileOpening(const QString& path);
    void cancelLoading();
    void loadFinished();
    // The mapping of a table: the one given (its blanks as the file proposes), the one kept for
    // the file (Open Recent) or the dialog's (proposing the one kept for the file or its shape);
    // nullopt when the user cancelled or the time column chosen cannot time the rows.
    std::optional<analysis::ColumnMapping> chooseMapping(LoadResult& r, const QString& path);
    // The rate of mapping from its time column over every row, where the column or its unit is
    // not the proposal's and the user typed no rate; false (said by failed) when it does not
    // increase.
    bool measureTime(const LoadResult& r, analysis::ColumnMapping& mapping,
                     const analysis::ColumnMapping& proposal, const QString& path);
    // File > Open Recent: a table opens with the mapping kept for it, without the dialog.
    void openRecent(const QString& path);
    // The topics of a log are listed: asks which one and which fields, then reads them.
    void chooseLogTopic(const logs::LogContents& contents, const QString& path);
    void logLoaded(LoadResult& r, const QString& path);
    // Counts path as opened: the recent files, the folder, opened.
    void finishOpening(const QString& path);
    void addRecentFile(const QString& path);
    void rebuildRecentMenu();

    QMainWindow& window_;
    Presenter present_;
    QMenu* recentMenu_ = nullptr;
    QFutureWatcher<LoadResult> loader_;
    QString loadingPath_;
    std::optional<LogSelection> loadingLog_; // the log read now (nullopt: listing or a table)
    std::optional<analysis::ColumnMapping> loadingMapping_;
    bool loadingRecent_ = false; // opened from Open Recent: the mapping kept for it, no dialog
    bool openingRecent_ = false; // openRecent is calling openFile
    std::shared_ptr<std::atomic<double>> loadProgress_;
    std::shared_ptr<std::atomic<bool>> loadCancel_;
    store::ImportOptions importOptions_;
    QWidget* loadWidget_ = nullptr; // in the status bar while a file is opened
    QLabel* loadLabel_ = nullptr;
    QProgressBar* loadBar_ = nullptr;
    QTimer loadTimer_;
};

} // namespace imutester::ui
