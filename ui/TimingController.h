#pragma once

#include "logs/TimingQuality.h"

#include <QFutureWatcher>
#include <QObject>
#include <QString>

#include <memory>
#include <optional>

class QMainWindow;

namespace imutester::analysis {
struct DataSet;
}
namespace imutester::acquisition {
class AcquisitionSession;
}
namespace imutester::store {
class SampleStore;
}

namespace imutester::ui {

class Banner;
class TimingPanel;

// The timing of the samples on screen: a log's, measured as it was read, or a store's device
// clock t_us (a recording, the live board), measured in the background when asked for; shown in
// the timing panel (a non-modal dialog of the window, kept for the session) and, for a log whose
// timestamps are not equidistant, in the window's timing banner.
class TimingController : public QObject {
    Q_OBJECT
public:
    // window: the panel's parent and the status bar's owner; banner: the window's timing banner.
    TimingController(QMainWindow& window, Banner& banner);
    ~TimingController() override; // waits for a measurement still running

    // The data on screen changed: forgets the log's figures and hides the banner; a store with
    // a t_us column (a recording) is measured when the panel is asked for.
    void followData(const analysis::DataSet& data);
    // A log's timestamps, measured as it was read; says so in the banner when they are not
    // equidistant.
    void setLogTiming(const QString& source, const logs::TimingQuality& quality);
    // Shows the panel for the data on screen (session: the live session, else null; its history
    // is measured then); false when the data has no timestamps.
    bool showPanel(const acquisition::AcquisitionSession* session);
    [[nodiscard]] QString bannerText() const;

signals:
    // The panel got its figures (showPanel).
    void shown(const QString& summary);

private:
    // Shows quality in the panel, raised, and says so (shown).
    void present(TimingPanel& panel, const QString& source, const logs::TimingQuality& quality);

    QMainWindow& window_;
    Banner& banner_;
    std::optional<logs::TimingQuality> logTiming_;
    std::shared_ptr<const store::SampleStore> store_;
    QString source_;
    QFutureWatcher<logs::TimingQuality> watcher_;
    QString pendingSource_; // what the running measurement measures
};

} // namespace imutester::ui
