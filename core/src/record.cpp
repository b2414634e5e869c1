// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/record.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace sspc {

namespace {

void write_string(std::string& out, std::string_view s) {
    out += '"';
    for (const char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(static_cast<unsigned char>(c)));
            out += buf;
        } else {
            out += c;
        }
    }
    out += '"';
}

bool is_container(const Record& r) {
    return std::holds_alternative<Record::List>(r.data()) ||
           std::holds_alternative<Record::Object>(r.data());
}

void write(std::string& out, const Record& r, int indent, int depth) {
    const std::string pad(size_t(indent * (depth + 1)), ' '), close(size_t(indent * depth), ' ');
    std::visit(
        [&](const auto& v) {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::nullptr_t>) {
                out += "null";
            } else if constexpr (std::is_same_v<T, bool>) {
                out += v ? "true" : "false";
            } else if constexpr (std::is_same_v<T, long long> || std::is_same_v<T, std::uint64_t>) {
                out += std::to_string(v);
            } else if constexpr (std::is_same_v<T, double>) {
                if (!std::isfinite(v)) {
                    out += "null";  // JSON has no NaN or Inf
                    return;
                }
                char text[32];
                const auto [end, ec] = std::to_chars(text, text + sizeof text, v);
                out.append(text, end);
            } else if constexpr (std::is_same_v<T, std::string>) {
                write_string(out, v);
            } else if constexpr (std::is_same_v<T, Record::List>) {
                // Lists of scalars stay on one line; lists of objects get one line each.
                const bool nested = !v.empty() && is_container(v.front());
                out += '[';
                for (size_t i = 0; i < v.size(); ++i) {
                    out += i ? (nested ? ",\n" + pad : ", ") : (nested ? "\n" + pad : "");
                    write(out, v[i], indent, depth + 1);
                }
                out += nested ? "\n" + close + "]" : "]";
            } else {
                out += '{';
                for (size_t i = 0; i < v.size(); ++i) {
                    out += (i ? ",\n" : "\n") + pad;
                    write_string(out, v[i].first);
                    out += ": ";
                    write(out, v[i].second, indent, depth + 1);
                }
                out += v.empty() ? "}" : "\n" + close + "}";
            }
        },
        r.data());
}

}  // namespace

Record::Record(const std::vector<std::string>& names) : data_(List(names.begin(), names.end())) {}

Record::Record(const std::vector<double>& numbers) : data_(List(numbers.begin(), numbers.end())) {}

Record& Record::set(std::string_view key, Record value) {
    if (!std::holds_alternative<Object>(data_)) data_ = Object{};
    Object& members = std::get<Object>(data_);
    for (auto& [k, v] : members)
        if (k == key) {
            v = std::move(value);
            return *this;
        }
    members.emplace_back(std::string(key), std::move(value));
    return *this;
}

const Record* Record::find(std::string_view key) const {
    if (const Object* members = std::get_if<Object>(&data_))
        for (const auto& [k, v] : *members)
            if (k == key) return &v;
    return nullptr;
}

std::string Record::to_json(int indent) const {
    std::string out;
    write(out, *this, indent, 0);
    return out + "\n";
}

}  // namespace sspc
