// SPDX-License-Identifier: GPL-3.0-or-later
// The table of every option of Options: its one name (C++ member, Python keyword and
// attribute, report key, Blender property; the command line spells it with dashes), its type,
// range and a one-line description. The command line, the Python module, its stubs, the
// reports and the Blender add-on are all made from this table.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "sspc/options.hpp"
#include "sspc/record.hpp"

namespace sspc {

/// How an option's value is spelled.
enum class OptionType {
    Bool,     ///< true / false
    Int,      ///< a whole number in [min, max]
    Seed,     ///< a whole number in [0, 2^64)
    Real,     ///< a finite number in [min, max]
    Setting,  ///< "A", "B", "C" or "D"
};

/// One option's value: bool (Bool), long long (Int), std::uint64_t (Seed), double (Real),
/// std::string (Setting).
using OptionValue = std::variant<bool, long long, std::uint64_t, double, std::string>;

/// One row of the table.
struct OptionInfo {
    std::string_view name;  ///< "early_stopping_patience"
    OptionType type;
    double min = 0.0, max = 0.0;  ///< the valid range of Int and Real options (max: +inf
                                  ///< when unbounded; an Int is still at most INT_MAX)
    std::string_view doc;         ///< one line for help texts and tooltips
};

/// Every option, in the order of Options' members.
std::span<const OptionInfo> option_table();

/// The row named `name`, or nullptr.
const OptionInfo* find_option(std::string_view name);

/// The value of option `info` in `options` (a float member as the shortest decimal that reads
/// back as it, e.g. 0.01 rather than 0.009999999776).
OptionValue get_option(const Options& options, const OptionInfo& info);

/// Sets option `info` to `value`, which must hold the option's type (a Seed option also takes
/// a long long >= 0, a Real one a long long). Ranges are validate()'s business. Returns "" or
/// the problem without the option's name, which callers put first in their own spelling
/// (`--window`, `window`): "needs a whole number".
std::string set_option(Options& options, const OptionInfo& info, const OptionValue& value);

/// Parses `text` as option `info`'s value ("12", "0.5", "true", "D") and sets it. Returns ""
/// or the problem as set_option() does: "needs a whole number (got 'x')".
std::string set_option_text(Options& options, const OptionInfo& info, std::string_view text);

/// The value as text: "true", "12", "0.01", "D".
std::string option_value_text(const OptionValue& value);

/// The options as a record: {"preset": ..., then every option of the table by name}.
Record options_record(const Options& options);

/// The type's name for errors and docs: "bool", "int", "seed", "float", "setting".
std::string_view option_type_name(OptionType type);

}  // namespace sspc
