// SPDX-License-Identifier: GPL-3.0-or-later
// Record: a JSON-shaped value (null, bool, number, string, list, keyed object). Reports are
// made of records; one writer (to_json) turns them into JSON text, and the Python module
// turns them into dicts and lists.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace sspc {

class Record {
  public:
    using List = std::vector<Record>;
    using Object = std::vector<std::pair<std::string, Record>>;  ///< keys in insertion order
    using Data = std::variant<std::nullptr_t, bool, long long, std::uint64_t, double, std::string,
                              List, Object>;

    Record() = default;  ///< null
    Record(std::nullptr_t) {}
    Record(bool v) : data_(v) {}
    Record(int v) : data_((long long)v) {}
    Record(long long v) : data_(v) {}
    Record(std::uint64_t v) : data_(v) {}
    Record(double v) : data_(v) {}
    Record(std::string v) : data_(std::move(v)) {}
    Record(std::string_view v) : data_(std::string(v)) {}
    Record(const char* v) : data_(std::string(v)) {}
    Record(List v) : data_(std::move(v)) {}
    Record(Object v) : data_(std::move(v)) {}
    Record(const std::vector<std::string>& names);  ///< a list of strings
    Record(const std::vector<double>& numbers);     ///< a list of numbers

    /// An empty object, to fill with set().
    static Record object() { return Record(Object{}); }

    /// Sets member `key` of an object (replacing one of that name); returns *this.
    Record& set(std::string_view key, Record value);

    const Data& data() const { return data_; }

    /// Member `key` of an object, or nullptr (also for a record that is not an object).
    const Record* find(std::string_view key) const;

    bool operator==(const Record& other) const = default;

    /// JSON text: one object member per line, `indent` spaces per level, lists of scalars on
    /// one line; numbers in their shortest round-trip form, NaN and infinities as null.
    std::string to_json(int indent = 2) const;

  private:
    Data data_;
};

}  // namespace sspc
