#include "gainsched/csv.hpp"

#include <charconv>
#include <cmath>
#include <system_error>
#include <utility>

#include <fmt/format.h>

#include "gainsched/error.hpp"

namespace gs {

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos)
    return std::string(text);
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"')
      quoted += '"';
    quoted += c;
  }
  quoted += '"';
  return quoted;
}

std::string csv_row(const std::vector<std::string>& fields) {
  std::string row;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i > 0)
      row += ',';
    row += csv_field(fields[i]);
  }
  row += '\n';
  return row;
}

CsvReader::CsvReader(std::string_view text, std::string source)
    : text_(text), source_(std::move(source)) {}

bool CsvReader::next(std::vector<std::string>& fields) {
  fields.clear();
  const std::size_t size = text_.size();
  const auto at_line_end = [&](std::size_t i) {
    return i < size &&
           (text_[i] == '\n' || (text_[i] == '\r' && (i + 1 == size || text_[i + 1] == '\n')));
  };
  // A line ending: LF, CRLF, or a CR that ends the text.
  const auto skip_line_end = [&] {
    if (text_[position_] == '\r')
      ++position_;
    if (position_ < size && text_[position_] == '\n')
      ++position_;
    ++line_;
  };
  while (at_line_end(position_))
    skip_line_end();
  if (position_ >= size)
    return false;
  record_line_ = line_;
  std::string field;
  for (;;) {
    if (position_ < size && text_[position_] == '"') {
      const std::size_t opened = line_;
      ++position_;
      for (;;) {
        if (position_ >= size) {
          throw ConfigError(fmt::format(
              "{}:{}: the quoted field that opens on this line never ends (no closing '\"')",
              source_, opened));
        }
        const char c = text_[position_++];
        if (c == '"') {
          if (position_ < size && text_[position_] == '"') {
            field += '"';
            ++position_;
            continue;
          }
          break;
        }
        if (c == '\n')
          ++line_;
        field += c;
      }
      if (position_ < size && text_[position_] != ',' && !at_line_end(position_)) {
        throw ConfigError(fmt::format(
            "{}:{}: text after the closing quote of field {} (RFC 4180: a quoted field ends at "
            "its closing quote; a '\"' inside it is written '\"\"')",
            source_, line_, fields.size() + 1));
      }
    } else {
      while (position_ < size && text_[position_] != ',' && !at_line_end(position_)) {
        if (text_[position_] == '"') {
          throw ConfigError(fmt::format(
              "{}:{}: a '\"' inside unquoted field {} (RFC 4180: quote the whole field and "
              "double its quotes)",
              source_, line_, fields.size() + 1));
        }
        field += text_[position_++];
      }
    }
    fields.push_back(std::move(field));
    field.clear();
    if (position_ >= size)
      return true;
    if (text_[position_] == ',') {
      ++position_;
      continue;
    }
    skip_line_end();
    return true;
  }
}

std::optional<double> parse_decimal(std::string_view text) {
  if (text.empty() || text.find_first_not_of("+-0123456789.eE") != std::string_view::npos)
    return std::nullopt;
  // from_chars reads no leading '+'; one is allowed before the digits ("+-1" is not a number).
  std::string_view digits = text;
  if (digits.front() == '+') {
    digits.remove_prefix(1);
    if (digits.empty() || digits.front() == '-' || digits.front() == '+')
      return std::nullopt;
  }
  double value = 0.0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value,
                                            std::chars_format::general);
  if (end != digits.data() + digits.size())
    return std::nullopt;
  if (error == std::errc::result_out_of_range) {
    // Too large, or too small: the exponent's sign tells which for a text of digits, a point
    // and one exponent (a mantissa as long as "0.000...1" with 400 zeros is not written).
    const auto e = digits.find_first_of("eE");
    const bool tiny = e != std::string_view::npos && e + 1 < digits.size() && digits[e + 1] == '-';
    if (!tiny)
      return std::nullopt;
    return digits.front() == '-' ? -0.0 : 0.0;
  }
  if (error != std::errc() || !std::isfinite(value))
    return std::nullopt;
  return value;
}

}  // namespace gs
