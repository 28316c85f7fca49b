#pragma once

#include <QFrame>

namespace imutester::ui {

// A one-line text that never widens the window: it takes the width the layout gives it and
// elides what does not fit ("…"), with the whole text in its tooltip and accessible name, so a
// readout that grows (a cursor over nine axes, a counter, an error) stays readable and the
// layout's minimum width stays what it was.
class ElidedLabel : public QFrame {
    Q_OBJECT
public:
    explicit ElidedLabel(QWidget* parent = nullptr);

    void setText(const QString& text);
    [[nodiscard]] QString text() const { return text_; }
    void clear() { setText(QString()); }
    void setAlignment(Qt::Alignment alignment);
    // True when the text is cut at the current width.
    [[nodiscard]] bool elided() const;

    [[nodiscard]] QSize sizeHint() const override;
    [[nodiscard]] QSize minimumSizeHint() const override;

protected:
    void paintEvent(QPaintEvent* event) override;

private:
    QString text_;
    Qt::Alignment alignment_ = Qt::AlignLeft | Qt::AlignVCenter;
};

} // namespace imutester::ui
