#include "io/JsonReader.h"

#include "io/InputError.h"

#include <cctype>
#include <charconv>
#include <cmath>

namespace imutester::io {
namespace {

// Recursive descent over the text, counting lines and columns as it goes.
class Parser {
public:
    Parser(std::string_view text, const std::string& source)
        : text_(text)
        , source_(source) {}

    JsonValue document() {
        JsonValue v = value(0);
        skipSpace();
        if (pos_ < text_.size()) {
            fail("unexpected text after the JSON value");
        }
        return v;
    }

private:
    // Nesting guard: a hostile file cannot exhaust the stack.
    static constexpr int kMaxDepth = 64;

    [[noreturn]] void fail(const std::string& reason) const {
        throw InputError(source_, line_, column_, reason);
    }

    void advance() {
        if (text_[pos_] == '\n') {
            ++line_;
            column_ = 1;
        } else {
            ++column_;
        }
        ++pos_;
    }

    void skipSpace() {
        while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                       text_[pos_] == '\n' || text_[pos_] == '\r')) {
            advance();
        }
    }

    void expect(char c) {
        skipSpace();
        if (pos_ >= text_.size() || text_[pos_] != c) {
            fail(std::string("expected '") + c + "'");
        }
        advance();
    }

    void literal(std::string_view word) {
        if (text_.substr(pos_, word.size()) != word) {
            fail("unknown word (expected a string, a number, true, false or null)");
        }
        for (std::size_t i = 0; i < word.size(); ++i) {
            advance();
        }
    }

    std::string string() {
        expect('"');
        std::string s;
        while (true) {
            if (pos_ >= text_.size() || text_[pos_] == '\n') {
                fail("unterminated string");
            }
            const char c = text_[pos_];
            advance();
            if (c == '"') {
                return s;
            }
            if (c != '\\') {
                s += c;
                continue;
            }
            if (pos_ >= text_.size()) {
                fail("unterminated string");
            }
            const char e = text_[pos_];
            advance();
            switch (e) {
            case '"':
            case '\\':
            case '/':
                s += e;
                break;
            case 'n':
                s += '\n';
                break;
            case 't':
                s += '\t';
                break;
            case 'u':
                // Configuration files are ASCII; other code points are kept as '?'.
                for (int i = 0; i < 4 && pos_ < text_.size(); ++i) {
                    advance();
                }
                s += '?';
                break;
            default:
                fail(std::string("unknown escape '\\") + e + "'");
            }
        }
    }

    double number() {
        std::size_t end = pos_;
        while (end < text_.size() &&
               (std::isdigit(static_cast<unsigned char>(text_[end])) || text_[end] == '-' ||
                text_[end] == '+' || text_[end] == '.' || text_[end] == 'e' || text_[end] == 'E')) {
            ++end;
        }
        double v = 0.0;
        const auto [ptr, ec] = std::from_chars(text_.data() + pos_, text_.data() + end, v);
        if (ec != std::errc() || ptr != text_.data() + end || !std::isfinite(v)) {
            fail("not a number: '" + std::string(text_.substr(pos_, end - pos_)) + "'");
        }
        while (pos_ < end) {
            advance();
        }
        return v;
    }

    JsonValue object(JsonValue v, int depth) {
        v.kind = JsonValue::Kind::Object;
        advance();
        skipSpace();
        if (pos_ < text_.size() && text_[pos_] == '}') {
            advance();
            return v;
        }
        while (true) {
            skipSpace();
            const std::size_t keyLine = line_;
            const std::size_t keyColumn = column_;
            std::string key = string();
            if (v.find(key) != nullptr) {
                throw InputError(source_, keyLine, keyColumn, "key '" + key + "' given twice");
            }
            expect(':');
            v.members.push_back(JsonMember{std::move(key), value(depth + 1)});
            skipSpace();
            if (pos_ < text_.size() && text_[pos_] == ',') {
                advance();
                continue;
            }
            expect('}');
            return v;
        }
    }

    JsonValue array(JsonValue v, int depth) {
        v.kind = JsonValue::Kind::Array;
        advance();
        skipSpace();
        if (pos_ < text_.size() && text_[pos_] == ']') {
            advance();
            return v;
        }
        while (true) {
            v.items.push_back(value(depth + 1));
            skipSpace();
            if (pos_ < text_.size() && text_[pos_] == ',') {
                advance();
                continue;
            }
            expect(']');
            return v;
        }
    }

    JsonValue value(int depth) {
        if (depth > kMaxDepth) {
            fail("nested too deeply");
        }
        skipSpace();
        if (pos_ >= text_.size()) {
            fail("unexpected end of the file (a value is missing)");
        }
        JsonValue v;
        v.line = line_;
        v.column = column_;
        const char c = text_[pos_];
        if (c == '{') {
            return object(std::move(v), depth);
        }
        if (c == '[') {
            return array(std::move(v), depth);
        }
        if (c == '"') {
            v.kind = JsonValue::Kind::String;
            v.string = string();
        } else if (c == 't' || c == 'f') {
            v.kind = JsonValue::Kind::Bool;
            v.boolean = c == 't';
            literal(c == 't' ? "true" : "false");
        } else if (c == 'n') {
            literal("null");
        } else {
            v.kind = JsonValue::Kind::Number;
            v.number = number();
        }
        return v;
    }

    std::string_view text_;
    const std::string& source_;
    std::size_t pos_ = 0;
    std::size_t line_ = 1;
    std::size_t column_ = 1;
};

} // namespace

const JsonValue* JsonValue::find(std::string_view key) const noexcept {
    for (const auto& [k, v] : members) {
        if (k == key) {
            return &v;
        }
    }
    return nullptr;
}

const char* JsonValue::kindName(Kind kind) noexcept {
    constexpr const char* names[] = {"null", "true/false", "number", "string", "array", "object"};
    return names[static_cast<int>(kind)];
}

JsonValue parseJson(std::string_view text, const std::string& source) {
    return Parser(text, source).document();
}

} // namespace imutester::io
