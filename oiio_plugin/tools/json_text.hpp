// The two JSON spellings the reports need: strings and numbers.
#pragma once

#include <string>
#include <string_view>

namespace sspc::cli {

/// `s` as a quoted JSON string with ", \ and control characters escaped.
std::string json_string(std::string_view s);

/// `v` as a JSON number ("%.9g"); "null" for NaN and infinities, which JSON lacks.
std::string json_number(double v);

}  // namespace sspc::cli
