#include "ProcedureSetupPage.h"

#include "ProcedureText.h"
#include "Version.h"

#include "serial/Ports.h"
#include "serial/SimulatedTransport.h"

#include <QCheckBox>
#include <QDateTime>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QSpinBox>
#include <QStandardPaths>
#include <QToolButton>

#include <exception>

namespace imutester::ui {
namespace {

QSpinBox* spin(int low, int high, int value) {
    auto* box = new QSpinBox;
    box->setRange(low, high);
    box->setValue(value);
    return box;
}

} // namespace

ProcedureSetupPage::ProcedureSetupPage(bool developerMode, double simulatedSpeed, QWidget* parent)
    : QWizardPage(parent)
    , developerMode_(developerMode)
    , simulatedSpeed_(simulatedSpeed) {
    setTitle(tr("Rotation test: setup"));
    setSubTitle(tr("The seed paper's eight steps (docs/procedure.md): static recordings at "
                   "f1, 2 f1, ..., then short recordings in several poses."));
    auto* form = new QFormLayout(this);
    port_ = new QLineEdit(QString::fromLatin1(serial::kSimulatedPortName));
    port_->setObjectName(QStringLiteral("port"));
    f1_ = new QDoubleSpinBox;
    f1_->setRange(0.1, 10000.0);
    f1_->setDecimals(2);
    f1_->setValue(15.0);
    f1_->setSuffix(QStringLiteral(" Hz"));
    steps_ = spin(1, 20, 3);
    poses_ = spin(2, 100, 6);
    dm_ = spin(1, 100000, 1);
    columns_ = spin(1, 200, 8);
    const int minimum = developerMode_ ? 64 : static_cast<int>(procedure::kMinimumStaticPoints);
    staticPoints_ = spin(minimum, 100'000'000, static_cast<int>(procedure::kMinimumStaticPoints));
    posePoints_ = spin(32, 10'000'000, 300);
    commandable_ = new QCheckBox(tr("The board takes RATE and POSE commands (the simulator)"));
    commandable_->setChecked(true);
    folder_ =
        new QLineEdit(QDir(QStandardPaths::writableLocation(QStandardPaths::DocumentsLocation))
                          .filePath(QStringLiteral("IMUTester/procedure-%1")
                                        .arg(QDateTime::currentDateTime().toString(
                                            QStringLiteral("yyyyMMdd-HHmmss")))));
    form->addRow(tr("Port"), portRow());
    form->addRow(tr("First sample frequency f1"), f1_);
    form->addRow(tr("Sample frequencies"), steps_);
    form->addRow(tr("Poses"), poses_);
    form->addRow(tr("Averaging factor step dm"), dm_);
    form->addRow(tr("Averaging factors per row"), columns_);
    form->addRow(tr("Points per static recording (at least 16000)"), staticPoints_);
    form->addRow(tr("Points per pose and frequency"), posePoints_);
    form->addRow(QString(), commandable_);
    form->addRow(tr("Report folder"), folderRow());
    // What the run will take, before it starts (the defaults: about 36 minutes).
    estimate_ = new QLabel;
    estimate_->setObjectName(QStringLiteral("estimate"));
    estimate_->setWordWrap(true);
    form->addRow(tr("Duration"), estimate_);
    error_ = new QLabel;
    error_->setWordWrap(true);
    form->addRow(error_);
    for (QSpinBox* box : {steps_, poses_, dm_, columns_, staticPoints_, posePoints_}) {
        connect(box, &QSpinBox::valueChanged, this, [this] {
            error_->setText(QString());
            emit completeChanged();
        });
    }
    connect(folder_, &QLineEdit::textChanged, this, &QWizardPage::completeChanged);
    connect(port_, &QLineEdit::textChanged, this, &QWizardPage::completeChanged);
    for (QSpinBox* box : {steps_, poses_, staticPoints_, posePoints_}) {
        connect(box, &QSpinBox::valueChanged, this, &ProcedureSetupPage::updateEstimate);
    }
    connect(f1_, &QDoubleSpinBox::valueChanged, this, &ProcedureSetupPage::updateEstimate);
    connect(port_, &QLineEdit::textChanged, this, &ProcedureSetupPage::updateEstimate);
    connect(commandable_, &QCheckBox::toggled, this, &ProcedureSetupPage::updateEstimate);
    updateEstimate();
}

// The port and its Browse: the ports found now (and the simulated board), or a typed path.
QHBoxLayout* ProcedureSetupPage::portRow() {
    auto* row = new QHBoxLayout;
    row->addWidget(port_, 1);
    auto* ports = new QToolButton;
    ports->setObjectName(QStringLiteral("browsePorts"));
    ports->setText(tr("Browse\u2026"));
    ports->setAccessibleName(tr("Browse ports"));
    ports->setPopupMode(QToolButton::InstantPopup);
    ports->setMenu(new QMenu(ports));
    connect(ports->menu(), &QMenu::aboutToShow, this, [this, ports] {
        QMenu* menu = ports->menu();
        menu->clear();
        QStringList names{QString::fromLatin1(serial::kSimulatedPortName)};
        try {
            for (const serial::PortInfo& p : serial::listPorts()) {
                names << QString::fromStdString(p.name);
            }
        } catch (const std::exception&) {
            // No port list on this system: the simulated board and a typed path remain.
        }
        for (const QString& name : names) {
            menu->addAction(name, this, [this, name] { port_->setText(name); });
        }
    });
    row->addWidget(ports);
    return row;
}

// The report folder and its Browse.
QHBoxLayout* ProcedureSetupPage::folderRow() {
    auto* row = new QHBoxLayout;
    row->addWidget(folder_, 1);
    auto* browse = new QToolButton;
    browse->setObjectName(QStringLiteral("browseFolder"));
    browse->setText(tr("Browse\u2026"));
    browse->setAccessibleName(tr("Browse for the report folder"));
    connect(browse, &QToolButton::clicked, this, [this] {
        const QString folder = QFileDialog::getExistingDirectory(
            this, tr("Report folder"), QFileInfo(folder_->text()).absolutePath());
        if (!folder.isEmpty()) {
            folder_->setText(folder);
        }
    });
    row->addWidget(browse);
    return row;
}

bool ProcedureSetupPage::validatePage() {
    const QString error = setupError();
    error_->setText(error);
    return error.isEmpty();
}

QString ProcedureSetupPage::port() const {
    return port_->text();
}

bool ProcedureSetupPage::simulatedPort() const {
    return port_->text() == QLatin1String(serial::kSimulatedPortName);
}

QString ProcedureSetupPage::reportFolder() const {
    return folder_->text();
}

double ProcedureSetupPage::estimatedSeconds() const {
    const double speed = simulatedPort() && simulatedSpeed_ > 0.0 ? simulatedSpeed_ : 1.0;
    return procedure::plannedDeviceSeconds(driverSettings()) / speed;
}

void ProcedureSetupPage::updateEstimate() {
    const procedure::DriverSettings s = driverSettings();
    const double total = procedure::plannedDeviceSeconds(s);
    procedure::DriverSettings still = s;
    still.poses = 0;
    const double stillSeconds = procedure::plannedDeviceSeconds(still);
    QString text = tr("About %1: the static recordings %2, then %3 poses of about %4 each.")
                       .arg(durationText(total), durationText(stillSeconds))
                       .arg(s.poses)
                       .arg(durationText((total - stillSeconds) / static_cast<double>(s.poses)));
    if (!commandable_->isChecked()) {
        text += tr(" Turning the board by hand and setting each rate add to it.");
    }
    if (simulatedPort() && simulatedSpeed_ != 1.0) {
        text += tr(" The simulated board runs %1 times faster: about %2.")
                    .arg(simulatedSpeed_)
                    .arg(durationText(estimatedSeconds()));
    }
    estimate_->setText(text);
}

procedure::DriverSettings ProcedureSetupPage::driverSettings() const {
    procedure::DriverSettings s;
    s.f1Hz = f1_->value();
    s.steps = static_cast<std::size_t>(steps_->value());
    s.poses = static_cast<std::size_t>(poses_->value());
    s.staticPoints = static_cast<std::size_t>(staticPoints_->value());
    s.posePoints = static_cast<std::size_t>(posePoints_->value());
    s.developerMode = developerMode_;
    s.commandRate = commandable_->isChecked();
    s.commandPose = commandable_->isChecked();
    s.port = port_->text().toStdString();
    s.appVersion = kVersion;
    s.recordingsFolder = QDir(folder_->text()).filePath(QStringLiteral("recordings")).toStdString();
    return s;
}

procedure::AnalysisSettings ProcedureSetupPage::analysisSettings() const {
    procedure::AnalysisSettings a;
    a.dm = dm_->value();
    a.columns = static_cast<std::size_t>(columns_->value());
    if (developerMode_) {
        a.minimumStaticPoints = 0;
    }
    return a;
}

void ProcedureSetupPage::setRun(const QString& port, double f1Hz, int steps, int poses,
                                int staticPoints, int posePoints, const QString& reportFolder) {
    port_->setText(port);
    f1_->setValue(f1Hz);
    steps_->setValue(steps);
    poses_->setValue(poses);
    staticPoints_->setValue(staticPoints);
    posePoints_->setValue(posePoints);
    folder_->setText(reportFolder);
}

QString ProcedureSetupPage::setupError() const {
    if (port_->text().trimmed().isEmpty()) {
        return tr("Choose a port (or \"%1\").")
            .arg(QString::fromLatin1(serial::kSimulatedPortName));
    }
    if (folder_->text().trimmed().isEmpty()) {
        return tr("Choose a report folder.");
    }
    if (f1_->value() * steps_->value() > 10000.0) {
        return tr("The rates f1 .. %1 f1 must stay below 10000 Hz.").arg(steps_->value());
    }
    const int largest = 1 + (columns_->value() - 1) * dm_->value();
    if (posePoints_->value() < 2 * largest) {
        return tr("%1 points per pose give fewer than two averages of the largest factor m = %2.")
            .arg(posePoints_->value())
            .arg(largest);
    }
    if (5 * largest + 1 > staticPoints_->value()) {
        return tr("The static recording is too short for m = %1.").arg(largest);
    }
    return {};
}

} // namespace imutester::ui
