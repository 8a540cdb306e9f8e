#include "csv.h"

#include <fstream>
#include <stdexcept>

#include "geomloss/sfm/errors.h"
#include "geomloss/sfm/text_io.h"

namespace geomloss::evaluation::detail {

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string csv_line(const std::vector<std::string>& fields) {
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) out += ',';
    out += csv_field(fields[i]);
  }
  out += '\n';
  return out;
}

std::vector<std::string> split_csv_line(std::string_view line) {
  std::vector<std::string> fields;
  std::size_t i = 0;
  for (;;) {
    std::string field;
    if (i < line.size() && line[i] == '"') {
      const std::size_t open = i++;
      for (;;) {
        if (i >= line.size()) {
          throw std::invalid_argument("column " + std::to_string(open + 1) +
                                      ": quoted field has no closing quote");
        }
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        field += line[i++];
      }
      if (i < line.size() && line[i] != ',') {
        throw std::invalid_argument("column " + std::to_string(i + 1) +
                                    ": expected ',' or the end of the line after a quoted field");
      }
    } else {
      while (i < line.size() && line[i] != ',') field += line[i++];
    }
    fields.push_back(std::move(field));
    if (i >= line.size()) break;
    ++i;  // the comma
  }
  return fields;
}

std::uint64_t for_each_csv_row(const std::filesystem::path& path,
                               const std::function<void(std::uint64_t, const std::vector<std::string>&)>& row) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw sfm::FormatError(path.string(), "cannot open the file");
  std::string line;
  std::uint64_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::string_view view = line;
    if (line_number == 1) view = sfm::strip_utf8_bom(view);
    std::vector<std::string> fields;
    try {
      fields = split_csv_line(view);
    } catch (const std::invalid_argument& e) {
      throw sfm::FormatError(path.string(), sfm::FormatError::Where::kLine, line_number, e.what());
    }
    row(line_number, fields);
  }
  return line_number;
}

}  // namespace geomloss::evaluation::detail
