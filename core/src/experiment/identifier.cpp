#include "gainsched/engine/experiment/identifier.hpp"

#include <cstdint>

#include <fmt/format.h>

#include "gainsched/limits.hpp"

namespace gs {

namespace {

/// The length of the UTF-8 sequence at `text[at]` and its code point, or 0 when it is not valid
/// UTF-8 (overlong forms and surrogates included).
std::size_t utf8_sequence(std::string_view text, std::size_t at, std::uint32_t& code_point) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  const unsigned char lead = byte(at);
  std::size_t length = 0;
  std::uint32_t minimum = 0;
  if (lead < 0x80) {
    code_point = lead;
    return 1;
  } else if ((lead & 0xE0) == 0xC0) {
    length = 2;
    code_point = lead & 0x1Fu;
    minimum = 0x80;
  } else if ((lead & 0xF0) == 0xE0) {
    length = 3;
    code_point = lead & 0x0Fu;
    minimum = 0x800;
  } else if ((lead & 0xF8) == 0xF0) {
    length = 4;
    code_point = lead & 0x07u;
    minimum = 0x10000;
  } else {
    return 0;
  }
  if (at + length > text.size())
    return 0;
  for (std::size_t i = 1; i < length; ++i) {
    if ((byte(at + i) & 0xC0) != 0x80)
      return 0;
    code_point = (code_point << 6) | (byte(at + i) & 0x3Fu);
  }
  const bool surrogate = code_point >= 0xD800 && code_point <= 0xDFFF;
  if (code_point < minimum || surrogate || code_point > 0x10FFFF)
    return 0;
  return length;
}

}  // namespace

std::string identifier_problem(std::string_view name) {
  if (name.empty())
    return "is empty";
  if (name.size() > limits::identifier_bytes) {
    return fmt::format("is {} bytes long, more than the limit of {} (limits::identifier_bytes)",
                       name.size(), limits::identifier_bytes);
  }
  if (name.front() == '.' || name.front() == '-')
    return fmt::format("starts with '{}'", name.front());
  if (name.find("..") != std::string_view::npos)
    return "contains '..'";
  for (std::size_t at = 0; at < name.size();) {
    std::uint32_t code_point = 0;
    const std::size_t length = utf8_sequence(name, at, code_point);
    if (length == 0) {
      return fmt::format("is not valid UTF-8 (byte 0x{:02x} at offset {})",
                         static_cast<unsigned char>(name[at]), at);
    }
    if (code_point < 0x20 || (code_point >= 0x7F && code_point <= 0x9F))
      return fmt::format("contains the control character U+{:04X}", code_point);
    if (length == 1) {
      for (const char refused : {'/', '\\', '"', '\'', '`'}) {
        if (name[at] == refused)
          return fmt::format("contains '{}'", refused);
      }
    }
    at += length;
  }
  return {};
}

}  // namespace gs
