#include "UnitCheckController.h"

#include "Banner.h"

#include <QFileInfo>
#include <QtConcurrent>

#include <exception>

namespace imutester::ui {

UnitCheckController::UnitCheckController(Banner& banner, Presenter present)
    : QObject(nullptr)
    , banner_(banner)
    , present_(std::move(present)) {
    connect(&watcher_, &QFutureWatcher<std::vector<analysis::UnitSuggestion>>::finished, this,
            &UnitCheckController::finished);
    banner_.addAction(tr("Use the Suggested Units"), [this](bool) { applySuggestions(); });
    banner_.setClosable(true);
    banner_.hide();
}

UnitCheckController::~UnitCheckController() {
    watcher_.waitForFinished();
}

void UnitCheckController::check(std::shared_ptr<const analysis::DataSet> data) {
    banner_.hide();
    suggestions_.clear();
    data_ = std::move(data);
    if (!data_ || watcher_.isRunning()) {
        return; // a check running: finished() checks the data on screen next
    }
    checking_ = data_;
    // Reads at most kPlausibilityRows rows of six or nine channels: the store's readers are
    // safe on any thread, and the data set is immutable.
    watcher_.setFuture(QtConcurrent::run([data = checking_] {
        try {
            return analysis::checkUnits(*data);
        } catch (const std::exception&) {
            return std::vector<analysis::UnitSuggestion>{}; // a store gone: nothing to say
        }
    }));
}

void UnitCheckController::finished() {
    std::vector<analysis::UnitSuggestion> found = watcher_.result();
    if (checking_ != data_) {
        checking_.reset();
        check(data_); // the data on screen changed meanwhile
        return;
    }
    checking_.reset();
    suggestions_ = std::move(found);
    if (!suggestions_.empty()) {
        // The file named once, at the start: each message names it for the command line.
        const std::string prefix = data_->source + ": ";
        QStringList lines;
        for (const analysis::UnitSuggestion& s : suggestions_) {
            const std::string line =
                s.message.starts_with(prefix) ? s.message.substr(prefix.size()) : s.message;
            lines << QString::fromStdString(line) + QLatin1Char('.');
        }
        QStringList use;
        for (const analysis::UnitSuggestion& s : suggestions_) {
            QStringList axes;
            for (const std::string& c : s.channels) {
                axes << QString::fromStdString(c);
            }
            QString as =
                tr("%1 as %2")
                    .arg(axes.join(QLatin1Char(' ')), QString::fromStdString(s.suggestedUnit));
            if (s.factor != 1.0) {
                as += tr(" (\u00d7 %1)").arg(s.factor, 0, 'g', 4);
            }
            use << as;
        }
        banner_.setText(tr("Units that cannot be right in %1: %2 Suggested: %3.")
                            .arg(QFileInfo(QString::fromStdString(data_->source)).fileName(),
                                 lines.join(QLatin1Char(' ')), use.join(QStringLiteral(", "))));
        banner_.show();
    }
    emit checked();
}

QString UnitCheckController::bannerText() const {
    return banner_.isHidden() ? QString() : banner_.text();
}

void UnitCheckController::applySuggestions() {
    if (!data_ || suggestions_.empty()) {
        return;
    }
    analysis::DataSet fixed = *data_;
    for (const analysis::UnitSuggestion& s : suggestions_) {
        fixed = analysis::applySuggestion(fixed, s);
    }
    const std::vector<analysis::UnitSuggestion> applied = suggestions_;
    const QString source = QString::fromStdString(fixed.source);
    present_(std::make_shared<const analysis::DataSet>(std::move(fixed)));
    emit this->applied(source, applied);
}

} // namespace imutester::ui
