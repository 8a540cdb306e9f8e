// RFC 4180 fields for the CSV files this module writes (per_image.csv, tables): a field that
// holds a comma, a double quote or a line break is quoted and its quotes doubled.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace geomloss::evaluation::detail {

std::string csv_field(std::string_view text);
std::string csv_line(const std::vector<std::string>& fields);  // ends in '\n'

// Splits one line (no line break inside quotes: our files never write one). Throws
// std::invalid_argument with the 1-based column of an unterminated quote or of text after a
// closing quote.
std::vector<std::string> split_csv_line(std::string_view line);

// Calls row(line, fields) for each line of the file, in order (line 1-based; a final '\r'
// removed, a UTF-8 byte order mark skipped on line 1) and returns the number of lines.
// sfm::FormatError naming the file when it cannot be opened, and its line for bad quoting.
std::uint64_t for_each_csv_row(const std::filesystem::path& path,
                               const std::function<void(std::uint64_t, const std::vector<std::string>&)>& row);

}  // namespace geomloss::evaluation::detail
