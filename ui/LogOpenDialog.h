#pragma once

#include "logs/LogTable.h"

#include <QDialog>

#include <optional>
#include <string>
#include <utility>
#include <vector>

class QCheckBox;
class QComboBox;
class QDialogButtonBox;
class QLabel;
class QTableWidget;

namespace imutester::ui {

// What to read from a log (ULog, ROS 1 bag, MCAP, rosbag2, timestamped CSV) into the window.
struct LogSelection {
    std::string topic;
    // Selectors for logs::ReadOptions::columns: a field's standard axis name (gx ... mz) where it
    // has one, so that the channels are named and grouped like a recording's, else the field.
    std::vector<std::string> columns;
    std::optional<logs::TimeUnit> csvTimeUnit; // a CSV log's timestamps; nullopt: detected
    bool angularRateInDegrees = true;          // rad/s shown as deg/s (the fit's units follow)
    // The unit the user set for a selector's values (issue 23: a bag that says rad/s and holds
    // deg/s); a selector not named here has the file's unit.
    std::vector<std::pair<std::string, std::string>> units{};
};

// The proposed IMU topic and its axes; nullopt when the log has no IMU topic.
[[nodiscard]] std::optional<LogSelection> proposedLogSelection(const logs::LogContents& contents);

// The topic picker: the log's topics with message count, rate and span, the proposed one
// selected; the selected topic's numeric fields, its axes ticked, each with its unit (the
// file's, overridable); for a CSV log the unit of its timestamps (detected, overridable);
// whether angular rates are shown in deg/s.
class LogOpenDialog : public QDialog {
    Q_OBJECT
public:
    LogOpenDialog(const logs::LogContents& contents, const LogSelection& proposal,
                  QWidget* parent = nullptr);

    [[nodiscard]] LogSelection selection() const;

private:
    void showTopic(int row);
    void updateOk();
    // The unit box of a field's row: the file's unit first, then the units a user may mean.
    void addUnitBox(int row, const QString& field, const QString& fileUnit);

    logs::LogContents contents_;
    QTableWidget* topics_ = nullptr;
    QTableWidget* fields_ = nullptr; // field (checkable), unit
    QComboBox* timeUnit_ = nullptr;
    QCheckBox* degrees_ = nullptr;
    QLabel* fieldsLabel_ = nullptr;
    QDialogButtonBox* buttons_ = nullptr;
    std::vector<std::string> proposedColumns_;
    std::string proposedTopic_;
};

} // namespace imutester::ui
