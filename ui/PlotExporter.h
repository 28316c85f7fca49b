#pragma once

#include "analysis/AllanJob.h"

#include <QDateTime>
#include <QList>
#include <QSize>
#include <QString>
#include <QStringList>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

class QCustomPlot;

namespace imutester::ui {

class TimeSeriesBuffer;

// What an export says about where its numbers come from (issue 23): the source (a file, a log's
// topic, a port), when it was exported, and the channels shown. In the image's title and the
// tables' headers.
struct ExportContext {
    QString source; // "" when unknown
    QDateTime exported = QDateTime::currentDateTimeUtc();
    QStringList channels;

    // "source — OADEV of gx, gy, gz (deg/s) — exported 2026-12-21 09:40 UTC".
    [[nodiscard]] QString title(const analysis::AllanJobResult& result) const;
    // "source — what — exported ..." (the time series' title).
    [[nodiscard]] QString title(const QString& what) const;
    // A file name to propose: the source's base name, the statistic and the units
    // ("board7_oadev_deg-s.png"), so that one board's export does not overwrite the last's.
    [[nodiscard]] QString proposedName(const analysis::AllanJobResult& result, const QString& what,
                                       const QString& suffix) const;
};

// Writes plots and tables to files. Image format from the file's suffix: .png, .jpg/.jpeg
// (raster at size pixels, tagged with dpi), .pdf and .svg (vector, size at dpi). Several plots
// are laid side by side (the whole view), each in proportion to its width on screen.
// Functions return an empty string on success, else the message to show (file and reason).
class PlotExporter {
public:
    // A title, when given, is a line above the plots.
    [[nodiscard]] static QString exportImage(const QList<QCustomPlot*>& plots, const QString& path,
                                             QSize size, double dpi, const QString& title = {});
    // The Allan points of every channel: CSV (one row per channel and tau) or JSON (the same
    // fields as `imutester-cli adev --format json`, one object per channel), from the suffix;
    // both with the source, the date and each channel's noise terms (its fit) or fit error.
    [[nodiscard]] static QString exportAllanTable(const analysis::AllanJobResult& result,
                                                  const QString& path,
                                                  const ExportContext& context = {});
    // Time and every column of buffer over [tBegin, tEnd] (all when not given) as CSV,
    // physical units unless raw. At once (TimeSeriesExport in one slice).
    [[nodiscard]] static QString exportTimeSeries(const TimeSeriesBuffer& buffer,
                                                  const QString& path, bool raw,
                                                  std::optional<std::pair<double, double>> range);
};

// The time series export in slices, so that a long recording (tens of millions of rows) is
// written in bounded memory while the GUI thread stays responsive: step() formats rows for about
// budgetMs and hands the text to a writer thread, which does every write, the sync and the final
// rename (the disk never blocks the caller; at most 8 MiB of text wait for it). The rows are
// fixed when it starts (a live history only grows, so they stay valid). The file appears only
// when the export is complete (written beside it, then renamed): an error or a cancel leaves
// whatever was there before.
class TimeSeriesExport {
public:
    TimeSeriesExport(const TimeSeriesBuffer& buffer, const QString& path, bool raw,
                     std::optional<std::pair<double, double>> range);
    ~TimeSeriesExport(); // cancels an export that did not finish
    TimeSeriesExport(const TimeSeriesExport&) = delete;
    TimeSeriesExport& operator=(const TimeSeriesExport&) = delete;

    // Creates the file beside the target and writes the header; "" or the message to show.
    [[nodiscard]] QString start();
    // Formats rows for about budgetMs; true when the file is complete (renamed into place) or
    // an error stopped it (finish() says which).
    bool step(int budgetMs);
    // "" when the file was written, else the message to show. Call after step() returned true.
    [[nodiscard]] QString finish() const;
    // Drops the export: the partial file is removed, the target left as it was.
    void cancel();
    [[nodiscard]] double progress() const noexcept;
    [[nodiscard]] std::size_t rows() const noexcept { return end_ - begin_; }

private:
    struct Writer;

    const TimeSeriesBuffer& buffer_;
    QString path_;
    bool raw_;
    std::size_t begin_ = 0;
    std::size_t end_ = 0;
    std::size_t next_ = 0;
    std::string text_;
    std::shared_ptr<Writer> writer_;
    bool closed_ = false; // every row handed to the writer
};

} // namespace imutester::ui
