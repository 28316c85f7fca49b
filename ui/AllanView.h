#pragma once

#include "analysis/AllanJob.h"
#include "analysis/AllanSettings.h"

#include <QFutureWatcher>
#include <QHash>
#include <QWidget>
#include <qcustomplot.h>

#include <atomic>
#include <memory>
#include <vector>

class QCheckBox;
class QComboBox;
class QCPErrorBars;
class QCPGraph;
class QCPItemText;
class QCustomPlot;
class QLabel;
class QTableWidget;
class QToolButton;
class QVBoxLayout;

namespace imutester::ui {

class ElidedLabel;

// The log-log stability plot: one curve per selected channel with its confidence interval as
// error bars, the statistic and tau grid selectable, reference slopes, and the readouts the seed
// paper discusses (leftmost point, minimum, tau at the minimum). Every computation runs in a
// QtConcurrent job; the GUI thread only draws the answers.
class AllanView : public QWidget {
    Q_OBJECT
public:
    explicit AllanView(QWidget* parent = nullptr);
    ~AllanView() override;

    // Replaces the channels on offer (all checked unless checked lists a subset) and recomputes.
    void setChannels(std::vector<analysis::AllanChannelInput> channels, double tau0,
                     const QStringList& checked = {});
    void clear();

    // The settings of the widgets, frozen for a worker.
    [[nodiscard]] analysis::AllanSettings settings() const;
    void setStatistic(allan::Statistic statistic);
    void setGrid(const QString& grid);
    [[nodiscard]] QStringList checkedChannels() const;
    void setChannelChecked(const QString& name, bool checked);

    // The answer on screen, and the plot drawing it.
    [[nodiscard]] const analysis::AllanJobResult& result() const noexcept { return shown_; }
    [[nodiscard]] QCustomPlot* plot() const noexcept { return plot_; }
    [[nodiscard]] QCPGraph* curve(const QString& channel) const;
    [[nodiscard]] bool busy() const noexcept;
    // Live mode: the curves come from outside (showResult); a change of statistic, grid or
    // channels emits settingsChanged instead of starting a job here.
    void setLiveMode(bool live);
    [[nodiscard]] bool liveMode() const noexcept { return live_; }
    // Offers the channels by name (live mode), all checked unless the user unticked them.
    void setChannelNames(const QStringList& names);
    void showResult(analysis::AllanJobResult result);

    // The oversampling banners shown, by sensor name ("Magnetometer"), and their text.
    [[nodiscard]] QStringList bannerTexts() const;
    // Shows or hides the overlays of the oversampled sensors (the banners' buttons).
    void setShowRepaired(bool show);
    void setShowModel(bool show);
    // Graph of an overlay: "<channel> repaired" or "<channel> model", null when not drawn.
    [[nodiscard]] QCPGraph* overlay(const QString& name) const;
    // The noise-terms table's cell text (row per channel; column 0 the channel, 1..5 Q N B K R).
    [[nodiscard]] QString termText(int row, int column) const;

    // True after the user zoomed or panned: refreshes keep the ranges until resetZoom().
    [[nodiscard]] bool zoomed() const noexcept { return zoomed_; }
    void resetZoom();
    // The tooltip of a drawn point (tau, sigma, interval, n, noise type); "" for none.
    [[nodiscard]] QString pointToolTip(const QString& channel, int index) const;
    // The reference slopes' labels on screen, in pixels (they never overlap), and the tau the
    // slope fan is anchored at.
    [[nodiscard]] std::vector<QRectF> slopeLabelRects() const;
    [[nodiscard]] double slopeAnchorTau() const noexcept { return anchor_.tau; }

signals:
    // A computed result is on screen (after every refresh).
    void resultShown();
    // Live mode: the user changed what to compute.
    void settingsChanged();

public slots:
    void recompute();

private:
    void start();
    void showCurves(analysis::AllanJobResult curves);
    void finished();
    void draw();
    void drawSlopes();
    void describePlot();
    void updateReadouts();
    void updateTerms();
    void rebuildChannelMenu();
    void updateBanners();
    [[nodiscard]] noise::Sensor sensorFor(const std::string& channel) const;
    [[nodiscard]] QString pointToolTipAt(QPointF pixel) const;

    QComboBox* statistic_ = nullptr;
    QComboBox* grid_ = nullptr;
    QToolButton* channelsButton_ = nullptr;
    QCheckBox* errorBars_ = nullptr;
    QCheckBox* slopes_ = nullptr;
    ElidedLabel* status_ = nullptr;
    QToolButton* resetZoom_ = nullptr;
    QToolButton* cancel_button_ = nullptr;
    QWidget* bannerBox_ = nullptr; // holds banners_, shown when it has any
    QVBoxLayout* banners_ = nullptr;
    QCustomPlot* plot_ = nullptr;
    QTableWidget* readouts_ = nullptr;
    QTableWidget* terms_ = nullptr;

    std::vector<analysis::AllanChannelInput> channels_;
    QStringList checked_;
    double tau0_ = 1.0;
    analysis::AllanJobResult shown_;
    QHash<QString, QCPGraph*> curves_;
    std::vector<QCPErrorBars*> bars_;
    std::vector<QCPGraph*> slopeGraphs_;
    std::vector<QCPItemText*> slopeLabels_;
    // Where the slope fan is anchored (kept over refreshes, see drawSlopes).
    struct SlopeAnchor {
        std::string channel;
        allan::Statistic statistic = allan::Statistic::Oadev;
        double tau = 0.0;
    };
    SlopeAnchor anchor_;
    bool zoomed_ = false;
    bool drawing_ = false; // range changes made by draw() are not the user's
    QCPRange autoX_{0.01, 1000};
    QCPRange autoY_{1e-4, 1};

    QFutureWatcher<analysis::AllanJobResult> watcher_;
    std::shared_ptr<std::atomic<bool>> cancel_;
    std::uint64_t generation_ = 0;
    bool pending_ = false; // a request came while a job ran: start again when it ends
    // New channels since the last whole result: early curves show no old verdicts.
    bool sourceChanged_ = true;
    bool live_ = false;
    bool showRepaired_ = false;
    bool showModel_ = false;
    QStringList liveNames_;
    std::vector<QWidget*> bannerWidgets_;
    QHash<QString, QCPGraph*> overlays_;
};

} // namespace imutester::ui
