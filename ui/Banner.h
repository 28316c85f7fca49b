#pragma once

#include <QColor>
#include <QFrame>

#include <functional>

class QAbstractButton;
class QHBoxLayout;
class QLabel;

namespace imutester::ui {

// A strip of text across a view with optional action buttons: errors, warnings and the
// oversampling notice are shown this way, inside the window and never as a modal dialog.
class Banner : public QFrame {
    Q_OBJECT
public:
    enum class Kind { Info, Warning, Error };

    explicit Banner(Kind kind, QWidget* parent = nullptr);

    void setKind(Kind kind);
    void setText(const QString& text);
    [[nodiscard]] QString text() const;
    // Adds a button; a checkable one calls action with its state, others with true.
    QAbstractButton* addAction(const QString& label, std::function<void(bool)> action,
                               bool checkable = false);
    // Shows a close button that hides the banner.
    void setClosable(bool closable);
    // A longer explanation under the text, hidden until setDetailsVisible(true).
    void setDetails(const QString& text);
    void setDetailsVisible(bool visible);

protected:
    void paintEvent(QPaintEvent* event) override;

private:
    QColor background_;
    QColor border_;
    QLabel* icon_ = nullptr;
    QLabel* label_ = nullptr;
    QString text_; // as given; the label's copy may carry break opportunities
    QLabel* details_ = nullptr;
    QHBoxLayout* buttons_ = nullptr;
    QAbstractButton* close_ = nullptr;
};

} // namespace imutester::ui
