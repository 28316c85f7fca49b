#include "PlotExporter.h"

#include "TimeSeriesBuffer.h"

#include "io/JsonWriter.h"

#include <QFile>
#include <QFileInfo>
#include <QImage>
#include <QPdfWriter>
#include <QSaveFile>
#include <QSvgGenerator>

#include <qcustomplot.h>

#include <cmath>

namespace imutester::ui {
namespace {

// Paints the plots side by side into a device of size pixels.
void paintPlots(QCPPainter& painter, const QList<QCustomPlot*>& plots, QSize size) {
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
        painter.save();
        painter.translate(x, 0);
        p->toPainter(&painter, w, size.height());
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

} // namespace

QStringList PlotExporter::imageSuffixes() {
    return {QStringLiteral("png"), QStringLiteral("jpg"), QStringLiteral("pdf"),
            QStringLiteral("svg")};
}

QString PlotExporter::exportImage(const QList<QCustomPlot*>& plots, const QString& path, QSize size,
                                  double dpi) {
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
            paintPlots(painter, plots, size);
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
        QCPPainter painter;
        if (!painter.begin(&writer)) {
            return QObject::tr("Cannot write %1 (check the folder and the free space)").arg(path);
        }
        painter.setMode(QCPPainter::pmVectorized);
        painter.setMode(QCPPainter::pmNoCaching);
        paintPlots(painter, plots, size);
        painter.end();
        return QFileInfo(path).size() > 0 ? QString() : QObject::tr("Cannot write %1").arg(path);
    }
    if (suffix == QLatin1String("svg")) {
        QSvgGenerator generator;
        generator.setFileName(path);
        generator.setSize(size);
        generator.setViewBox(QRect(QPoint(0, 0), size));
        generator.setResolution(static_cast<int>(std::lround(dpi)));
        generator.setTitle(QStringLiteral("IMUTester"));
        QCPPainter painter;
        if (!painter.begin(&generator)) {
            return QObject::tr("Cannot write %1 (check the folder)").arg(path);
        }
        painter.setMode(QCPPainter::pmVectorized);
        painter.setMode(QCPPainter::pmNoCaching);
        paintPlots(painter, plots, size);
        painter.end();
        return {};
    }
    return QObject::tr("Cannot export %1: use .png, .jpg, .pdf or .svg").arg(path);
}

QString PlotExporter::exportAllanTable(const AllanJobResult& result, const QString& path) {
    const QString suffix = QFileInfo(path).suffix().toLower();
    const std::string stat(allan::statisticName(result.settings.statistic));
    if (suffix == QLatin1String("json")) {
        io::JsonWriter json;
        json.beginObject()
            .field("stat", stat)
            .field("taus", result.settings.grid)
            .field("tau0", result.settings.tau0)
            .field("confidence", result.settings.confidence)
            .key("channels")
            .beginArray();
        for (const AllanChannelResult& ch : result.channels) {
            json.beginObject().field("name", ch.name).field("unit", ch.unit);
            json.field("samples", ch.deviation.samples);
            if (!ch.error.empty()) {
                json.field("error", ch.error);
            }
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
        return writeText(path, json.str() + '\n');
    }
    std::string text = "# IMUTester Allan table: " + stat;
    text += ", taus " + result.settings.grid + "\n";
    text += "channel,unit,tau,m,n,dev,dev_low,dev_high,edf,alpha\n";
    for (const AllanChannelResult& ch : result.channels) {
        for (const allan::DeviationPoint& p : ch.deviation.points) {
            text += ch.name;
            text += ',' + ch.unit + ',' + csvNumber(p.tau) + ',' + std::to_string(p.m) + ',' +
                    std::to_string(p.n) + ',' + csvNumber(p.dev) + ',' + csvNumber(p.devLow) + ',' +
                    csvNumber(p.devHigh) + ',' + csvNumber(p.edf) + ',' + std::to_string(p.alpha) +
                    '\n';
        }
    }
    return writeText(path, text);
}

QString PlotExporter::exportTimeSeries(const TimeSeriesBuffer& buffer, const QString& path,
                                       bool raw, std::optional<std::pair<double, double>> range) {
    std::size_t begin = 0;
    std::size_t end = buffer.size();
    if (range) {
        std::tie(begin, end) = buffer.indexRange(range->first, range->second);
    }
    // The units as a header line the window reads back (ui/DataSet.h, columnUnit).
    std::string text = "# units: s";
    for (const TimeSeriesBuffer::Column& c : buffer.columns()) {
        text += ", ";
        text += raw && c.scale != 1.0 ? "counts" : c.unit;
    }
    text += "\nt_s";
    for (const TimeSeriesBuffer::Column& c : buffer.columns()) {
        text += ',';
        text += c.name;
    }
    text += '\n';
    text.reserve(text.size() + (end - begin) * (buffer.columns().size() + 1) * 12);
    for (std::size_t i = begin; i < end; ++i) {
        text += csvNumber(buffer.timeAt(i));
        for (std::size_t k = 0; k < buffer.columns().size(); ++k) {
            const TimeSeriesBuffer::Column& c = buffer.columns()[k];
            text += ',';
            text += csvNumber(buffer.valueAt(static_cast<int>(k), i) * (raw ? 1.0 : c.scale));
        }
        text += '\n';
    }
    return writeText(path, text);
}

} // namespace imutester::ui
