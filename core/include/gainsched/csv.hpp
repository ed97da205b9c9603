#pragma once
// CSV as RFC 4180 writes it: a field holding a comma, a double quote, CR or LF is enclosed in
// double quotes, and its quotes are doubled. Every CSV file gainsched writes goes through here.

#include <string>
#include <string_view>
#include <vector>

namespace gs {

/// `text` as one CSV field, quoted only when it needs to be.
std::string csv_field(std::string_view text);
/// The fields joined by commas, each through csv_field, ending with a newline.
std::string csv_row(const std::vector<std::string>& fields);

}  // namespace gs
