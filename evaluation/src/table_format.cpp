// Markdown, LaTeX and CSV renderings of a Table (table_format.h).
#include "geomloss/evaluation/table_format.h"

#include <stdexcept>

#include "csv.h"

namespace geomloss::evaluation {

namespace {

std::vector<std::string> csv_fields(const std::vector<TableCell>& row) {
  std::vector<std::string> out;
  for (const TableCell& cell : row) out.insert(out.end(), cell.csv.begin(), cell.csv.end());
  return out;
}

void check_spans(const Table& table) {
  const std::size_t header_fields = csv_fields(table.header).size();
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    std::size_t width = 0;
    for (const TableCell& cell : table.rows[r]) {
      if (cell.span < 1) throw std::invalid_argument("table '" + table.title + "': span < 1");
      width += static_cast<std::size_t>(cell.span);
    }
    if (width != table.header.size() || csv_fields(table.rows[r]).size() != header_fields) {
      throw std::invalid_argument("table '" + table.title + "': row " + std::to_string(r + 1) +
                                  " covers " + std::to_string(width) + " columns and " +
                                  std::to_string(csv_fields(table.rows[r]).size()) +
                                  " CSV fields, the header " +
                                  std::to_string(table.header.size()) + " and " +
                                  std::to_string(header_fields));
    }
  }
}

std::string markdown_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

// Each cell once per column it covers.
template <typename Field>
std::vector<std::string> expanded(const std::vector<TableCell>& row, Field field) {
  std::vector<std::string> out;
  for (const TableCell& cell : row) {
    for (int i = 0; i < cell.span; ++i) out.push_back(field(cell));
  }
  return out;
}

}  // namespace

TableCell plain_cell(const std::string& text) { return {text, latex_escape(text), {text}, 1}; }

std::string latex_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': case '%': case '$': case '#': case '_': case '{': case '}':
        out += '\\';
        out += c;
        break;
      case '~': out += "\\textasciitilde{}"; break;
      case '^': out += "\\textasciicircum{}"; break;
      case '\\': out += "\\textbackslash{}"; break;
      default: out += c;
    }
  }
  return out;
}

std::string latex_text(const std::string& text) {
  static const std::pair<const char*, const char*> symbols[] = {
      {"σ", "$\\sigma$"}, {"β", "$\\beta$"}, {"²", "$^2$"}, {"³", "$^3$"}, {"°", "$^\\circ$"},
      {"↦", "$\\mapsto$"}, {"×", "$\\times$"}, {"ç", "\\c{c}"}};
  std::string out = latex_escape(text);
  for (const auto& [utf8, latex] : symbols) {
    for (std::size_t at = out.find(utf8); at != std::string::npos; at = out.find(utf8, at)) {
      out.replace(at, std::string(utf8).size(), latex);
      at += std::string(latex).size();
    }
  }
  return out;
}

std::string to_markdown(const Table& table) {
  check_spans(table);
  std::string out = "### " + table.title + "\n\n";
  auto line = [&](const std::vector<std::string>& cells) {
    out += "|";
    for (const std::string& c : cells) out += " " + markdown_escape(c) + " |";
    out += "\n";
  };
  line(expanded(table.header, [](const TableCell& c) { return c.text; }));
  out += "|";
  for (std::size_t i = 0; i < table.header.size(); ++i) out += i == 0 ? "---|" : "---:|";
  out += "\n";
  for (const auto& row : table.rows) line(expanded(row, [](const TableCell& c) { return c.text; }));
  for (const std::string& note : table.notes) out += "\n_" + markdown_escape(note) + "_\n";
  return out;
}

std::string to_latex(const Table& table) {
  check_spans(table);
  std::string out = "\\begin{table}[t]\n\\centering\n\\caption{" + latex_escape(table.title) +
                    "}\n\\begin{tabular}{l";
  for (std::size_t i = 1; i < table.header.size(); ++i) out += 'c';
  out += "}\n\\hline\n";
  auto line = [&](const std::vector<TableCell>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i > 0) out += " & ";
      if (cells[i].span > 1) {
        out += "\\multicolumn{" + std::to_string(cells[i].span) + "}{c}{" + cells[i].latex + "}";
      } else {
        out += cells[i].latex;
      }
    }
    out += " \\\\\n";
  };
  line(table.header);
  out += "\\hline\n";
  for (const auto& row : table.rows) line(row);
  out += "\\hline\n\\end{tabular}\n";
  for (const std::string& note : table.notes) {
    out += "\\par{\\footnotesize " + latex_escape(note) + "}\n";
  }
  out += "\\end{table}\n";
  return out;
}

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string to_html(const Table& table) {
  check_spans(table);
  std::string out = "<table>\n<caption>" + html_escape(table.title) + "</caption>\n<thead><tr>";
  for (const TableCell& c : table.header) out += "<th>" + html_escape(c.text) + "</th>";
  out += "</tr></thead>\n<tbody>\n";
  for (const auto& row : table.rows) {
    out += "<tr>";
    for (const TableCell& c : row) {
      out += c.span > 1 ? "<td colspan=\"" + std::to_string(c.span) + "\">" : std::string("<td>");
      out += html_escape(c.text) + "</td>";
    }
    out += "</tr>\n";
  }
  out += "</tbody>\n</table>\n";
  for (const std::string& note : table.notes) out += "<p class=\"note\">" + html_escape(note) + "</p>\n";
  return out;
}

std::string to_csv(const Table& table) {
  check_spans(table);
  std::string out = detail::csv_line(csv_fields(table.header));
  for (const auto& row : table.rows) out += detail::csv_line(csv_fields(row));
  return out;
}

}  // namespace geomloss::evaluation
