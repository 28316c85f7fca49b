#include "ElidedLabel.h"

#include <QPainter>

#include <algorithm>

namespace imutester::ui {
namespace {

// The width a readout asks for at most; it may get more from a stretching layout.
constexpr int kPreferredChars = 40;

} // namespace

ElidedLabel::ElidedLabel(QWidget* parent)
    : QFrame(parent) {
    setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
}

void ElidedLabel::setText(const QString& text) {
    if (text == text_) {
        return;
    }
    text_ = text;
    setToolTip(text);
    setAccessibleName(text);
    update();
}

void ElidedLabel::setAlignment(Qt::Alignment alignment) {
    alignment_ = alignment;
    update();
}

bool ElidedLabel::elided() const {
    return fontMetrics().horizontalAdvance(text_) > contentsRect().width();
}

QSize ElidedLabel::sizeHint() const {
    const QFontMetrics fm = fontMetrics();
    const int width =
        std::min(fm.horizontalAdvance(text_), kPreferredChars * fm.averageCharWidth());
    return {width + 2 * frameWidth(), fm.height() + 2 * frameWidth()};
}

QSize ElidedLabel::minimumSizeHint() const {
    const QFontMetrics fm = fontMetrics();
    return {fm.horizontalAdvance(QStringLiteral("\u2026")) + 2 * frameWidth(),
            fm.height() + 2 * frameWidth()};
}

void ElidedLabel::paintEvent(QPaintEvent* event) {
    QFrame::paintEvent(event);
    QPainter painter(this);
    const QRect r = contentsRect();
    const QString shown = fontMetrics().elidedText(text_, Qt::ElideRight, r.width());
    painter.setPen(palette().color(QPalette::WindowText));
    painter.drawText(r, static_cast<int>(alignment_ | Qt::TextSingleLine), shown);
}

} // namespace imutester::ui
