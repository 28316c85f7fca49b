#include "Banner.h"

#include "PlotStyle.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QPushButton>
#include <QStyle>
#include <QToolButton>
#include <QVBoxLayout>

namespace imutester::ui {

Banner::Banner(Kind kind, QWidget* parent)
    : QFrame(parent) {
    setObjectName(QStringLiteral("banner"));
    auto* layout = new QHBoxLayout(this);
    layout->setContentsMargins(8, 4, 4, 4);
    icon_ = new QLabel(this);
    layout->addWidget(icon_, 0, Qt::AlignTop);
    auto* texts = new QVBoxLayout;
    label_ = new QLabel(this);
    label_->setObjectName(QStringLiteral("bannerText"));
    label_->setWordWrap(true);
    label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    texts->addWidget(label_);
    details_ = new QLabel(this);
    details_->setWordWrap(true);
    details_->setVisible(false);
    texts->addWidget(details_);
    layout->addLayout(texts, 1);
    buttons_ = new QHBoxLayout;
    buttons_->setSpacing(4);
    layout->addLayout(buttons_);
    auto* close = new QToolButton(this);
    close->setAutoRaise(true);
    close->setText(QStringLiteral("\u2715"));
    close->setToolTip(tr("Dismiss"));
    close->setAccessibleName(tr("Dismiss"));
    close->setVisible(false);
    connect(close, &QToolButton::clicked, this, &QWidget::hide);
    layout->addWidget(close, 0, Qt::AlignTop);
    close_ = close;
    setKind(kind);
}

void Banner::setKind(Kind kind) {
    const bool dark = PlotStyle::darkPalette();
    QString background;
    QString border;
    QStyle::StandardPixmap pixmap = QStyle::SP_MessageBoxInformation;
    switch (kind) {
    case Kind::Info:
        background = dark ? QStringLiteral("#1d3447") : QStringLiteral("#e6f1fb");
        border = QStringLiteral("#4a90c8");
        break;
    case Kind::Warning:
        background = dark ? QStringLiteral("#4a3b12") : QStringLiteral("#fff4d6");
        border = QStringLiteral("#d9a21b");
        pixmap = QStyle::SP_MessageBoxWarning;
        break;
    case Kind::Error:
        background = dark ? QStringLiteral("#4d1f1f") : QStringLiteral("#fde7e7");
        border = QStringLiteral("#d04040");
        pixmap = QStyle::SP_MessageBoxCritical;
        break;
    }
    // Painted here rather than by a style sheet: a style sheet gives the banner and each of
    // its children a style of their own, which was most of a banner's construction in a
    // profile (about 1.5 ms of the GUI thread each).
    background_ = QColor(background);
    border_ = QColor(border);
    update();
    const int size = style()->pixelMetric(QStyle::PM_SmallIconSize);
    icon_->setPixmap(style()->standardIcon(pixmap).pixmap(size, size));
}

void Banner::setText(const QString& text) {
    text_ = text;
    // A path or a long token is one word to a wrapping label, which then asks for its whole
    // width and widens the window: let it break after a separator (a zero-width space).
    // A run of 40 characters without one gets one too.
    constexpr int kLongestRun = 40;
    QString shown;
    shown.reserve(text.size() + text.size() / 8);
    int run = 0;
    for (const QChar c : text) {
        shown += c;
        run = c.isSpace() ? 0 : run + 1;
        if (c == u'/' || c == u'\\' || c == u'_' || c == u',' || run >= kLongestRun) {
            shown += QChar(0x200B);
            run = 0;
        }
    }
    label_->setText(shown);
    label_->setAccessibleName(text);
}

void Banner::paintEvent(QPaintEvent* /*event*/) {
    QPainter painter(this);
    painter.setRenderHint(QPainter::Antialiasing);
    painter.setPen(QPen(border_, 1.0));
    painter.setBrush(background_);
    painter.drawRoundedRect(QRectF(rect()).adjusted(0.5, 0.5, -0.5, -0.5), 4.0, 4.0);
}

QString Banner::text() const {
    return text_;
}

QAbstractButton* Banner::addAction(const QString& label, std::function<void(bool)> action,
                                   bool checkable) {
    auto* button = new QPushButton(label, this);
    button->setCheckable(checkable);
    if (checkable) {
        connect(button, &QPushButton::toggled, this, [action](bool on) { action(on); });
    } else {
        connect(button, &QPushButton::clicked, this, [action] { action(true); });
    }
    buttons_->addWidget(button);
    return button;
}

void Banner::setClosable(bool closable) {
    close_->setVisible(closable);
}

void Banner::setDetails(const QString& text) {
    details_->setText(text);
}

void Banner::setDetailsVisible(bool visible) {
    details_->setVisible(visible);
}

} // namespace imutester::ui
