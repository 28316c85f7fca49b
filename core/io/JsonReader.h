#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace imutester::io {

struct JsonMember;

// A JSON value as read from a small configuration file, with the line and column it starts at,
// so that a message about it can say where it is. Objects keep their keys in file order.
struct JsonValue {
    enum class Kind { Null, Bool, Number, String, Array, Object };
    Kind kind = Kind::Null;
    bool boolean = false;
    double number = 0.0;
    std::string string;
    std::vector<JsonValue> items;    // Array
    std::vector<JsonMember> members; // Object, in file order (a vector of a type completed below:
                                     // not std::pair, which clang wants complete here)
    std::size_t line = 0;
    std::size_t column = 0;

    // The member named key of an object, or null when there is none.
    [[nodiscard]] const JsonValue* find(std::string_view key) const noexcept;
    [[nodiscard]] static const char* kindName(Kind kind) noexcept; // "number", "object", ...
};

// One key of an object and its value.
struct JsonMember {
    std::string key;
    JsonValue value;
};

// Parses a whole JSON document (RFC 8259; a duplicated key is an error). Throws io::InputError
// "source:line:column: reason" for malformed text.
[[nodiscard]] JsonValue parseJson(std::string_view text, const std::string& source);

} // namespace imutester::io
