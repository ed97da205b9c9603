#pragma once
// Names that become file or folder names (controllers, scenarios, budgets, the experiment, the
// plant's variables): the one rule that keeps them from escaping or corrupting an output folder.
//
// An identifier is 1 to limits::identifier_bytes bytes of valid UTF-8 with no control character
// (U+0000-U+001F, U+007F-U+009F), no '/', '\', '"', '\'' or '`', no "..", and does not start with
// '.' or '-'. Commas and spaces are allowed: CSV fields are quoted (csv.hpp).

#include <string>
#include <string_view>

namespace gs {

/// Why `name` is not an identifier ("contains '/'", ...), or an empty string when it is one.
std::string identifier_problem(std::string_view name);

}  // namespace gs
