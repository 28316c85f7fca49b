#include "PlotExporter.h"

#include "AllanText.h"
#include "TimeSeriesBuffer.h"

#include "io/JsonWriter.h"
#include "noise/NoiseUnits.h"
#include "store/Folders.h"

#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QFontMetrics>
#include <QImage>
#include <QPdfWriter>
#include <QSaveFile>
#include <QSvgGenerator>

#include <qcustomplot.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

#include <fcntl.h>
#include <unistd.h>

namespace imutester::ui {
namespace {

// Paints the title (when given) in a band at the top and the plots side by side under it into a
// device of size pixels. A plot given less room than it has on screen is laid out at its screen
// size and scaled down, so its legend and labels are not cut (issue 23: the whole view at the
// Allan plot's size cut its legend).
void paintPlots(QCPPainter& painter, const QList<QCustomPlot*>& plots, QSize size,
                const QString& title) {
    int top = 0;
    if (!title.isEmpty()) {
        QFont font = plots.front()->font();
        font.setPixelSize(std::clamp(size.height() / 45, 11, 28));
        const int band = QFontMetrics(font).height() * 3 / 2;
        painter.save();
        painter.setFont(font);
        painter.setPen(Qt::black);
        painter.drawText(QRect(4, 0, size.width() - 8, band), Qt::AlignCenter | Qt::TextSingleLine,
                         QFontMetrics(font).elidedText(title, Qt::ElideMiddle, size.width() - 8));
        painter.restore();
        top = band;
    }
    const int height = std::max(16, size.height() - top);
    int totalWidth = 0;
    for (const QCustomPlot* p : plots) {
        totalWidth += std::max(1, p->width());
    }
    int x = 0;
    for (int i = 0; i < plots.size(); ++i) {
        QCustomPlot* p = plots[i];
        const int w = i + 1 == plots.size()
                          ? size.width() - x
                          : size.width() * std::max(1, p->width()) / std::max(1, totalWidth);
        const double scale = std::min(
            {1.0, double(w) / std::max(1, p->width()), double(height) / std::max(1, p->height())});
        painter.save();
        painter.translate(x, top);
        painter.scale(scale, scale);
        p->toPainter(&painter, static_cast<int>(std::lround(w / scale)),
                     static_cast<int>(std::lround(height / scale)));
        painter.restore();
        x += w;
    }
}

QString writeText(const QString& path, const std::string& text) {
    QSaveFile file(path);
    if (!file.open(QIODevice::WriteOnly | QIODevice::Text)) {
        return QObject::tr("Cannot write %1: %2").arg(path, file.errorString());
    }
    file.write(text.data(), static_cast<qint64>(text.size()));
    if (!file.commit()) {
        return QObject::tr("Cannot write %1: %2").arg(path, file.errorString());
    }
    return {};
}

std::string csvNumber(double v) {
    return std::isfinite(v) ? io::JsonWriter::number(v) : "nan";
}

std::string isoDate(const QDateTime& when) {
    return when.toUTC().toString(Qt::ISODate).toStdString();
}

// A channel's terms in the datasheet units the window shows (as `imutester-cli fit` writes
// them), or nothing for a unit without a sensor's form.
std::optional<noise::RateUnit> fitUnit(const analysis::AllanChannelResult& ch) {
    return noise::parseRateUnit(ch.unit);
}

void writeFit(io::JsonWriter& json, const analysis::AllanChannelResult& ch) {
    if (!ch.fit) {
        if (!ch.fitError.empty()) {
            json.field("fit_error", ch.fitError);
        }
        return;
    }
    const std::optional<noise::RateUnit> unit = fitUnit(ch);
    json.key("fit").beginObject();
    json.field("tau_min", ch.fit->tauMin).field("tau_max", ch.fit->tauMax);
    json.key("terms").beginObject();
    for (const noise::NoiseTerm term : noise::kNoiseTerms) {
        const noise::TermEstimate& e = (*ch.fit)[term];
        const noise::UnitForm form =
            unit ? noise::termUnits(noise::sensorOf(*unit), *unit, term).primary
                 : noise::UnitForm{ch.unit, 1.0};
        json.key(noise::termName(term))
            .beginObject()
            .field("value", e.value * form.factor)
            .field("sigma", e.sigma * form.factor)
            .field("unit", form.unit)
            .field("resolved", e.resolved)
            .field("upper_limit", e.upperLimit * form.factor)
            .endObject();
    }
    json.endObject().endObject();
}

std::string allanJson(const analysis::AllanJobResult& result, const ExportContext& context) {
    io::JsonWriter json;
    json.beginObject()
        .field("source", context.source.toStdString())
        .field("exported", isoDate(context.exported))
        .field("stat", std::string(allan::statisticName(result.settings.statistic)))
        .field("taus", result.settings.grid)
        .field("tau0", result.settings.tau0)
        .field("confidence", result.settings.confidence)
        .key("channels")
        .beginArray();
    for (const analysis::AllanChannelResult& ch : result.channels) {
        json.beginObject().field("name", ch.name).field("unit", ch.unit);
        json.field("samples", ch.deviation.samples);
        if (!ch.error.empty()) {
            json.field("error", ch.error);
        }
        writeFit(json, ch);
        json.key("points").beginArray();
        for (const allan::DeviationPoint& p : ch.deviation.points) {
            json.beginObject()
                .field("tau", p.tau)
                .field("m", p.m)
                .field("n", p.n)
                .field("dev", p.dev);
            // The live view skips intervals; finite values only in JSON.
            if (std::isfinite(p.devLow) && std::isfinite(p.devHigh)) {
                json.field("dev_low", p.devLow).field("dev_high", p.devHigh);
            }
            if (std::isfinite(p.edf)) {
                json.field("edf", p.edf);
            }
            json.field("alpha", p.alpha).endObject();
        }
        json.endArray().endObject();
    }
    json.endArray().endObject();
    return json.str() + '\n';
}

// The CSV's header: what, from where, when, and each channel's fit as a comment line
// ("# fit gx: Q 1.2e-05 +- 3e-06 deg, N ..."), then the column names.
std::string allanCsvHeader(const analysis::AllanJobResult& result, const ExportContext& context) {
    std::string text =
        "# IMUTester Allan table: " + std::string(allan::statisticName(result.settings.statistic)) +
        ", taus " + result.settings.grid + "\n";
    text += "# source: " +
            (context.source.isEmpty() ? std::string("(unknown)") : context.source.toStdString()) +
            "\n";
    text += "# exported: " + isoDate(context.exported) + "\n";
    for (const analysis::AllanChannelResult& ch : result.channels) {
        if (!ch.fit) {
            if (!ch.fitError.empty()) {
                text += "# fit " + ch.name + ": " + ch.fitError + "\n";
            }
            continue;
        }
        const std::optional<noise::RateUnit> unit = fitUnit(ch);
        text += "# fit " + ch.name + ":";
        const char* separator = " ";
        for (const noise::NoiseTerm term : noise::kNoiseTerms) {
            const noise::TermEstimate& e = (*ch.fit)[term];
            const noise::UnitForm form =
                unit ? noise::termUnits(noise::sensorOf(*unit), *unit, term).primary
                     : noise::UnitForm{ch.unit, 1.0};
            text += separator + std::string(noise::termName(term)) + ' ';
            text += e.resolved ? csvNumber(e.value * form.factor) + " +- " +
                                     csvNumber(e.sigma * form.factor)
                               : "below " + csvNumber(e.upperLimit * form.factor);
            text += ' ' + form.unit;
            separator = ", ";
        }
        text += "\n";
    }
    return text + "channel,unit,tau,m,n,dev,dev_low,dev_high,edf,alpha\n";
}

std::string allanCsv(const analysis::AllanJobResult& result, const ExportContext& context) {
    std::string text = allanCsvHeader(result, context);
    for (const analysis::AllanChannelResult& ch : result.channels) {
        for (const allan::DeviationPoint& p : ch.deviation.points) {
            text += ch.name;
            text += ',' + ch.unit + ',' + csvNumber(p.tau) + ',' + std::to_string(p.m) + ',' +
                    std::to_string(p.n) + ',' + csvNumber(p.dev) + ',' + csvNumber(p.devLow) + ',' +
                    csvNumber(p.devHigh) + ',' + csvNumber(p.edf) + ',' + std::to_string(p.alpha) +
                    '\n';
        }
    }
    return text;
}

// A piece of a file name: letters, digits, '.', '-' and '_' kept, the rest '-'.
QString namePart(const QString& text) {
    QString out;
    for (const QChar c : text) {
        out += c.isLetterOrNumber() || c == QLatin1Char('.') || c == QLatin1Char('_') ||
                       c == QLatin1Char('-')
                   ? c
                   : QLatin1Char('-');
    }
    return out;
}

QStringList unitsOf(const analysis::AllanJobResult& result) {
    QStringList units;
    for (const analysis::AllanChannelResult& ch : result.channels) {
        const QString unit = QString::fromStdString(ch.unit);
        if (ch.error.empty() && !unit.isEmpty() && !units.contains(unit)) {
            units << unit;
        }
    }
    return units;
}

} // namespace

QString ExportContext::title(const analysis::AllanJobResult& result) const {
    QString what = statisticTitle(result.settings.statistic);
    if (!channels.isEmpty()) {
        what += QObject::tr(" of %1").arg(channels.join(QStringLiteral(", ")));
    }
    const QStringList units = unitsOf(result);
    if (!units.isEmpty()) {
        what += QStringLiteral(" (%1)").arg(units.join(QStringLiteral(", ")));
    }
    return title(what);
}

QString ExportContext::title(const QString& what) const {
    QStringList parts;
    if (!source.isEmpty()) {
        parts << source;
    }
    parts << what;
    parts << QObject::tr("exported %1")
                 .arg(exported.toUTC().toString(QStringLiteral("yyyy-MM-dd HH:mm 'UTC'")));
    return parts.join(QStringLiteral(" \u2014 "));
}

QString ExportContext::proposedName(const analysis::AllanJobResult& result, const QString& what,
                                    const QString& suffix) const {
    QString base = QFileInfo(source).completeBaseName();
    if (base.isEmpty()) {
        base = QStringLiteral("imutester");
    }
    QStringList parts{namePart(base), what};
    for (const QString& unit : unitsOf(result)) {
        parts << namePart(unit);
    }
    return parts.join(QLatin1Char('_')) + QLatin1Char('.') + suffix;
}

QString PlotExporter::exportImage(const QList<QCustomPlot*>& plots, const QString& path, QSize size,
                                  double dpi, const QString& title) {
    if (plots.isEmpty() || size.width() < 16 || size.height() < 16 || !(dpi >= 10.0)) {
        return QObject::tr("Cannot export %1: choose at least 16 x 16 pixels and 10 dpi").arg(path);
    }
    const QString suffix = QFileInfo(path).suffix().toLower();
    if (suffix == QLatin1String("png") || suffix == QLatin1String("jpg") ||
        suffix == QLatin1String("jpeg")) {
        QImage image(size, QImage::Format_ARGB32);
        image.fill(Qt::white);
        const int dotsPerMeter = static_cast<int>(std::lround(dpi / 0.0254));
        image.setDotsPerMeterX(dotsPerMeter);
        image.setDotsPerMeterY(dotsPerMeter);
        {
            QCPPainter painter(&image);
            painter.setRenderHint(QPainter::Antialiasing);
            paintPlots(painter, plots, size, title);
        }
        if (!image.save(path, nullptr, suffix == QLatin1String("png") ? -1 : 92)) {
            return QObject::tr("Cannot write %1 (check the folder and the free space)").arg(path);
        }
        return {};
    }
    if (suffix == QLatin1String("pdf")) {
        QPdfWriter writer(path);
        writer.setResolution(static_cast<int>(std::lround(dpi)));
        writer.setPageSize(QPageSize(QSizeF(size.width() / dpi * 72.0, size.height() / dpi * 72.0),
                                     QPageSize::Point, QString(), QPageSize::ExactMatch));
        writer.setPageMargins(QMarginsF(0, 0, 0, 0));
        writer.setCreator(QStringLiteral("IMUTester"));
        writer.setTitle(title);
        QCPPainter painter;
        if (!painter.begin(&writer)) {
            return QObject::tr("Cannot write %1 (check the folder and the free space)").arg(path);
        }
        painter.setMode(QCPPainter::pmVectorized);
        painter.setMode(QCPPainter::pmNoCaching);
        paintPlots(painter, plots, size, title);
        painter.end();
        return QFileInfo(path).size() > 0 ? QString() : QObject::tr("Cannot write %1").arg(path);
    }
    if (suffix == QLatin1String("svg")) {
        QSvgGenerator generator;
        generator.setFileName(path);
        generator.setSize(size);
        generator.setViewBox(QRect(QPoint(0, 0), size));
        generator.setResolution(static_cast<int>(std::lround(dpi)));
        generator.setTitle(title.isEmpty() ? QStringLiteral("IMUTester") : title);
        QCPPainter painter;
        if (!painter.begin(&generator)) {
            return QObject::tr("Cannot write %1 (check the folder)").arg(path);
        }
        painter.setMode(QCPPainter::pmVectorized);
        painter.setMode(QCPPainter::pmNoCaching);
        paintPlots(painter, plots, size, title);
        painter.end();
        return {};
    }
    return QObject::tr("Cannot export %1: use .png, .jpg, .pdf or .svg").arg(path);
}

QString PlotExporter::exportAllanTable(const analysis::AllanJobResult& result, const QString& path,
                                       const ExportContext& context) {
    const QString suffix = QFileInfo(path).suffix().toLower();
    return writeText(path, suffix == QLatin1String("json") ? allanJson(result, context)
                                                           : allanCsv(result, context));
}

QString PlotExporter::exportTimeSeries(const TimeSeriesBuffer& buffer, const QString& path,
                                       bool raw, std::optional<std::pair<double, double>> range) {
    TimeSeriesExport job(buffer, path, raw, range);
    if (QString error = job.start(); !error.isEmpty()) {
        return error;
    }
    while (!job.step(1000)) {
    }
    return job.finish();
}

// The writer thread and what it shares with the exporter.
struct TimeSeriesExport::Writer {
    std::mutex mutex;
    std::condition_variable changed;
    std::deque<std::string> blocks;
    std::size_t pendingBytes = 0;
    bool close = false;  // no more blocks: sync and rename
    bool cancel = false; // stop, remove the partial file
    bool done = false;   // the thread ended (file in place, or error, or cancelled)
    std::string error;
    int fd = -1;
    std::string part;
    std::string target;
    std::thread thread;

    void run() {
        std::unique_lock lock(mutex);
        for (;;) {
            changed.wait(lock, [&] { return cancel || close || !blocks.empty(); });
            if (cancel) {
                break;
            }
            if (blocks.empty() && close) {
                lock.unlock();
                std::string failure;
                if (::fdatasync(fd) != 0 && errno != EINVAL && errno != EROFS) {
                    failure = std::strerror(errno);
                }
                if (::close(fd) != 0 && failure.empty()) {
                    failure = std::strerror(errno);
                }
                fd = -1;
                if (failure.empty() && ::rename(part.c_str(), target.c_str()) != 0) {
                    failure = std::strerror(errno);
                }
                lock.lock();
                error = failure;
                break;
            }
            std::string block = std::move(blocks.front());
            blocks.pop_front();
            lock.unlock();
            std::string_view rest = block;
            std::string failure;
            while (!rest.empty()) {
                const ssize_t n = ::write(fd, rest.data(), rest.size());
                if (n < 0 && errno == EINTR) {
                    continue;
                }
                if (n <= 0) {
                    failure = std::strerror(n < 0 ? errno : EIO);
                    break;
                }
                rest.remove_prefix(static_cast<std::size_t>(n));
            }
            lock.lock();
            pendingBytes -= block.size();
            changed.notify_all();
            if (!failure.empty()) {
                error = failure;
                break;
            }
        }
        if (fd >= 0) {
            ::close(fd);
            fd = -1;
        }
        if (!error.empty() || cancel) {
            ::unlink(part.c_str());
        }
        done = true;
        changed.notify_all();
    }
};

TimeSeriesExport::TimeSeriesExport(const TimeSeriesBuffer& buffer, const QString& path, bool raw,
                                   std::optional<std::pair<double, double>> range)
    : buffer_(buffer)
    , path_(path)
    , raw_(raw)
    , end_(buffer.size()) {
    if (range) {
        std::tie(begin_, end_) = buffer.indexRange(range->first, range->second);
    }
    next_ = begin_;
}

TimeSeriesExport::~TimeSeriesExport() {
    cancel();
}

QString TimeSeriesExport::start() {
    auto w = std::make_shared<Writer>();
    w->target = QFile::encodeName(path_).toStdString();
    w->part = w->target + ".part-" + store::uniqueSuffix();
    w->fd = ::open(w->part.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (w->fd < 0) {
        return QObject::tr("Cannot write %1: %2")
            .arg(path_, QString::fromLocal8Bit(std::strerror(errno)));
    }
    writer_ = w;
    w->thread = std::thread([w] { w->run(); });
    // The units as a header line the window reads back (ui/DataSet.h, columnUnit).
    text_ = "# units: s";
    for (const TimeSeriesBuffer::Column& c : buffer_.columns()) {
        text_ += ", ";
        text_ += raw_ && c.scale != 1.0 ? "counts" : c.unit;
    }
    text_ += "\nt_s";
    for (const TimeSeriesBuffer::Column& c : buffer_.columns()) {
        text_ += ',';
        text_ += c.name;
    }
    text_ += '\n';
    return {};
}

bool TimeSeriesExport::step(int budgetMs) {
    if (!writer_) {
        return true;
    }
    Writer& w = *writer_;
    constexpr std::size_t kBlockRows = 4096;
    constexpr std::size_t kHandBytes = std::size_t{1} << 20;
    constexpr std::size_t kPendingBytes = std::size_t{8} << 20;
    QElapsedTimer clock;
    clock.start();
    const std::size_t columns = buffer_.columns().size();
    for (;;) {
        {
            std::unique_lock lock(w.mutex);
            if (w.done) {
                return true;
            }
            if (closed_) {
                // Only the writer's sync and rename are left: wait for them a little.
                w.changed.wait_for(lock, std::chrono::milliseconds(budgetMs),
                                   [&] { return w.done; });
                return w.done;
            }
            if (w.pendingBytes >= kPendingBytes) {
                // The disk is behind: give it the rest of this slice.
                w.changed.wait_for(lock, std::chrono::milliseconds(
                                             std::max<qint64>(0, budgetMs - clock.elapsed())));
                if (w.pendingBytes >= kPendingBytes) {
                    return false;
                }
            }
        }
        const std::size_t stop = std::min(end_, next_ + kBlockRows);
        for (std::size_t i = next_; i < stop; ++i) {
            text_ += csvNumber(buffer_.timeAt(i));
            for (std::size_t k = 0; k < columns; ++k) {
                const TimeSeriesBuffer::Column& c = buffer_.columns()[k];
                text_ += ',';
                text_ +=
                    csvNumber(buffer_.valueAt(static_cast<int>(k), i) * (raw_ ? 1.0 : c.scale));
            }
            text_ += '\n';
        }
        next_ = stop;
        if (text_.size() >= kHandBytes || next_ == end_) {
            const std::lock_guard lock(w.mutex);
            w.pendingBytes += text_.size();
            w.blocks.push_back(std::move(text_));
            text_.clear();
            closed_ = next_ == end_;
            w.close = closed_;
            w.changed.notify_all();
        }
        if (clock.elapsed() >= budgetMs && !closed_) {
            return false;
        }
    }
}

QString TimeSeriesExport::finish() const {
    if (!writer_) {
        return QObject::tr("Cannot write %1: the export was not started").arg(path_);
    }
    const std::lock_guard lock(writer_->mutex);
    if (!writer_->done) {
        return QObject::tr("Cannot write %1: the export is not finished").arg(path_);
    }
    return writer_->error.empty() ? QString()
                                  : QObject::tr("Cannot write %1: %2")
                                        .arg(path_, QString::fromLocal8Bit(writer_->error.c_str()));
}

void TimeSeriesExport::cancel() {
    if (!writer_) {
        return;
    }
    {
        const std::lock_guard lock(writer_->mutex);
        if (!writer_->done) {
            writer_->cancel = true;
            writer_->changed.notify_all();
        }
    }
    // At most the block being written is left to finish; the partial file goes with it.
    writer_->thread.join();
    writer_.reset();
}

double TimeSeriesExport::progress() const noexcept {
    return end_ > begin_ ? static_cast<double>(next_ - begin_) / static_cast<double>(end_ - begin_)
                         : 1.0;
}

} // namespace imutester::ui
