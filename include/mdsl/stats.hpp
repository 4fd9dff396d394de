// A minimal ordered JSON object writer for run statistics (--stats FILE.json): keys keep the
// order they were added in, so the file reads like the run's report and diffs cleanly.
// Doubles are written in their shortest form that reads back bit-exact (0.2, not %.17g's
// 0.20000000000000001, which looks like noise); NaN and infinities, which JSON cannot spell, are
// written as null.
#pragma once

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mdsl/io/error_text.hpp"

namespace mdsl {

class JsonObject {
public:
    JsonObject& add(const std::string& key, double value) { return set(key, number(value)); }
    JsonObject& add(const std::string& key, bool value) { return set(key, value ? "true" : "false"); }
    JsonObject& add(const std::string& key, const std::string& value) { return set(key, quote(value)); }
    JsonObject& add(const std::string& key, const char* value) { return set(key, quote(value)); }
    // Nested object, e.g. a block of timings.
    JsonObject& add(const std::string& key, const JsonObject& value) {
        set(key, std::string());
        for (auto& item : items_)
            if (item.key == key) item.child = std::make_shared<const JsonObject>(value);
        return *this;
    }

    // Any integer type (int, std::int64_t, std::uint64_t, std::size_t, ...) without the
    // ambiguity a fixed set of overloads has for `int` literals; bool has its own overload.
    template <class I, std::enable_if_t<std::is_integral_v<I> && !std::is_same_v<I, bool>, int> = 0>
    JsonObject& add(const std::string& key, I value) {
        if constexpr (std::is_signed_v<I>)
            return set(key, std::to_string(static_cast<long long>(value)));
        else
            return set(key, std::to_string(static_cast<unsigned long long>(value)));
    }

    std::string str() const { return render(0) + "\n"; }

    void write_file(const std::string& path) const {
        std::FILE* f = std::fopen(path.c_str(), "w");
        if (!f) throw std::runtime_error("cannot write JSON file '" + path + "': " + system_error_text(errno));
        const std::string text = str();
        // A full disk often shows only when fclose flushes the buffer: keep the first reason.
        errno = 0;
        const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size();
        int err = wrote ? 0 : errno;
        errno = 0;
        const bool closed = std::fclose(f) == 0;
        if (!closed && err == 0) err = errno;
        if (!wrote || !closed) throw std::runtime_error("cannot write JSON file '" + path + "': " + system_error_text(err));
    }

private:
    // Adding a key twice replaces its value in place: JSON objects must not repeat keys.
    JsonObject& set(const std::string& key, std::string value) {
        for (auto& item : items_)
            if (item.key == key) {
                item.scalar = std::move(value);
                item.child.reset();
                return *this;
            }
        items_.push_back(Item{key, std::move(value), nullptr});
        return *this;
    }

    static std::string number(double v) {
        if (!std::isfinite(v)) return "null";
        char buf[32];
        const auto res = std::to_chars(buf, buf + sizeof buf, v);
        return std::string(buf, res.ptr);
    }

    static std::string quote(const std::string& s) {
        std::string out = "\"";
        for (const char ch : s) {
            const unsigned char c = static_cast<unsigned char>(ch);
            switch (c) {
                case '"': out += "\\\""; break;
                case '\\': out += "\\\\"; break;
                case '\n': out += "\\n"; break;
                case '\r': out += "\\r"; break;
                case '\t': out += "\\t"; break;
                case '\b': out += "\\b"; break;
                case '\f': out += "\\f"; break;
                default:
                    if (c < 0x20) {
                        char buf[8];
                        std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(c));
                        out += buf;
                    } else {
                        out += ch;  // UTF-8 passes through unchanged
                    }
            }
        }
        return out + "\"";
    }

    std::string render(int depth) const {
        if (items_.empty()) return "{}";
        const std::string indent(std::size_t(2 * (depth + 1)), ' ');
        std::string out = "{\n";
        for (std::size_t k = 0; k < items_.size(); ++k) {
            const Item& item = items_[k];
            out += indent + quote(item.key) + ": " + (item.child ? item.child->render(depth + 1) : item.scalar);
            out += k + 1 < items_.size() ? ",\n" : "\n";
        }
        return out + std::string(std::size_t(2 * depth), ' ') + "}";
    }

    struct Item {
        std::string key;
        std::string scalar;                       // rendered value, unless child is set
        std::shared_ptr<const JsonObject> child;  // a copy of a nested object, rendered when needed
    };
    std::vector<Item> items_;
};

}  // namespace mdsl
