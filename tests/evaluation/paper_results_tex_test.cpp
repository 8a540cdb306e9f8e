// evaluation/data/paper_results.json against the paper itself: every entry's value is read again
// from the cell it cites (table, row, column; Figure 2's plot and beta) in the paper's LaTeX
// source, ../shared/paper/*.tex beside the source tree (skipped with a message when absent),
// and every cell of Tables 1-4 holding a number, and every point of Figure 2, is cited by some
// entry. The LaTeX is read here with its own small parser: tabular rows split at \\ and &,
// \multicolumn expanded, header lines joined as paper_results.h says, cells rendered as text
// (\cite dropped, \eqn{x} -> "(N)" from the order of the equation environments, math symbols
// as Unicode).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "geomloss/evaluation/paper_results.h"
#include "geomloss/testing/files.h"

#ifndef GEOMLOSS_SOURCE_DIR
#error "GEOMLOSS_SOURCE_DIR must name the source tree"
#endif

namespace geomloss::evaluation {
namespace {

namespace fs = std::filesystem;

fs::path paper_dir() { return fs::path(GEOMLOSS_SOURCE_DIR) / ".." / "shared" / "paper"; }

// The text between the braces that open at text[open] ('{'); npos-safe.
std::string braced(const std::string& text, std::size_t open, std::size_t* end = nullptr) {
  int depth = 0;
  for (std::size_t i = open; i < text.size(); ++i) {
    if (text[i] == '{') ++depth;
    if (text[i] == '}' && --depth == 0) {
      if (end != nullptr) *end = i + 1;
      return text.substr(open + 1, i - open - 1);
    }
  }
  throw std::runtime_error("unbalanced braces at " + std::to_string(open));
}

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
}

// label -> the number LaTeX gives it: equation environments counted in order.
std::map<std::string, int> equation_numbers(const std::string& tex) {
  std::map<std::string, int> numbers;
  int n = 0;
  for (std::size_t at = tex.find("\\begin{equation}"); at != std::string::npos;
       at = tex.find("\\begin{equation}", at + 1)) {
    ++n;
    const std::size_t end = tex.find("\\end{equation}", at);
    const std::size_t label = tex.find("\\label{", at);
    if (label != std::string::npos && label < end) numbers[braced(tex, label + 6)] = n;
  }
  return numbers;
}

// A cell's LaTeX as the paper prints it.
std::string render(std::string s, const std::map<std::string, int>& equations) {
  for (std::size_t at = s.find("\\cite{"); at != std::string::npos; at = s.find("\\cite{")) {
    std::size_t end = 0;
    braced(s, at + 5, &end);
    s.erase(at, end - at);
  }
  for (std::size_t at = s.find("\\eqn{"); at != std::string::npos; at = s.find("\\eqn{")) {
    std::size_t end = 0;
    const std::string label = braced(s, at + 4, &end);
    // The preamble: \newcommand{\eqn}[1]{(\ref{eqn:#1})}.
    s.replace(at, end - at, "(" + std::to_string(equations.at("eqn:" + label)) + ")");
  }
  for (const char* command : {"\\textit", "\\textbf"}) replace_all(s, command, "");
  const std::pair<const char*, const char*> symbols[] = {
      {"\\beta", "β"},   {"\\sigma", "σ"},  {"\\degree", "°"}, {"\\times", "×"}, {"\\mapsto", "↦"},
      {"\\%", "%"},      {"^2", "²"},       {"^3", "³"},       {"\\c c", "ç"},   {"$", ""},
      {"{", ""},         {"}", ""}};
  for (const auto& [from, to] : symbols) replace_all(s, from, to);
  std::string out;
  for (char c : s) {
    const bool blank = c == ' ' || c == '\t' || c == '\n';
    if (blank && (out.empty() || out.back() == ' ')) continue;
    out += blank ? ' ' : c;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

struct Cell {
  std::string text;
  int span = 1;
};

// Splits at `sep` outside braces.
std::vector<std::string> split_top(const std::string& s, const std::string& sep) {
  std::vector<std::string> parts;
  int depth = 0;
  std::size_t start = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '{') ++depth;
    if (s[i] == '}') --depth;
    if (depth == 0 && s.compare(i, sep.size(), sep) == 0 && (sep != "&" || i == 0 || s[i - 1] != '\\')) {
      parts.push_back(s.substr(start, i - start));
      start = i + sep.size();
      i += sep.size() - 1;
    }
  }
  parts.push_back(s.substr(start));
  return parts;
}

struct LatexTable {
  std::vector<std::string> columns;                         // joined header names
  std::vector<std::pair<std::string, std::vector<std::string>>> rows;  // label, cells
};

LatexTable parse_table(const std::string& block, const std::map<std::string, int>& equations) {
  const std::size_t begin = block.find("\\begin{tabular}");
  std::size_t spec_end = 0;
  braced(block, block.find('{', begin + 15), &spec_end);  // the column spec after \begin{tabular}
  const std::string body = block.substr(spec_end, block.find("\\end{tabular}") - spec_end);
  std::vector<std::vector<Cell>> header, rows;
  bool in_header = true;
  for (std::string raw : split_top(body, "\\\\")) {
    std::string trimmed = raw;
    trimmed.erase(0, trimmed.find_first_not_of(" \t\n"));
    if (trimmed.rfind("\\hline", 0) == 0) {
      std::string rest = trimmed.substr(6);
      rest.erase(0, rest.find_first_not_of(" \t\n"));
      if (rest.rfind("\\hline", 0) == 0) in_header = false;  // \hline \hline ends the header
    }
    replace_all(raw, "\\hline", "");
    if (raw.find_first_not_of(" \t\n") == std::string::npos) continue;
    std::vector<Cell> cells;
    for (const std::string& part : split_top(raw, "&")) {
      const std::size_t mc = part.find("\\multicolumn{");
      if (mc == std::string::npos) {
        cells.push_back({render(part, equations), 1});
        continue;
      }
      std::size_t end = 0;
      const int span = std::stoi(braced(part, mc + 12, &end));
      braced(part, end, &end);
      const std::string content = braced(part, end);
      cells.push_back({render(content, equations), span});
      for (int k = 1; k < span; ++k) cells.push_back({"", -1});  // covered by the one before
    }
    (in_header ? header : rows).push_back(cells);
  }
  LatexTable t;
  const std::size_t n = header.back().size();
  t.columns.assign(n, "");
  for (std::size_t c = 0; c < n; ++c) {
    std::string name;
    int previous_span = 1;
    for (const auto& line : header) {
      // The text of the cell covering column c on this line.
      std::size_t k = c;
      while (k > 0 && line[k].span == -1) --k;
      const Cell& cell = line[k];
      if (cell.text.empty()) continue;
      if (!name.empty()) name += previous_span > 1 ? " / " : " ";
      name += cell.text;
      previous_span = cell.span;
    }
    t.columns[c] = name;
  }
  for (const auto& line : rows) {
    if (line.empty() || line[0].text.empty()) continue;  // the blank separator row of Table 3
    std::vector<std::string> cells;
    for (std::size_t c = 0; c < line.size(); ++c) {
      std::size_t k = c;
      while (k > 0 && line[k].span == -1) --k;
      cells.push_back(line[k].text);
    }
    t.rows.emplace_back(line[0].text, cells);
  }
  return t;
}

// The numbers of a cell ("0.42m, 0.55°" -> 0.42, 0.55; "26,000" -> 26000; "4×3m" -> 4, 3).
std::vector<double> numbers_in(std::string s) {
  auto digit = [&](std::size_t i) { return i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); };
  // Thousands separators: a comma between a digit and exactly three digits.
  for (std::size_t i = 1; i + 3 < s.size() + 1; ++i) {
    if (s[i] == ',' && digit(i - 1) && digit(i + 1) && digit(i + 2) && digit(i + 3) && !digit(i + 4)) s.erase(i, 1);
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < s.size();) {
    if (std::isdigit(static_cast<unsigned char>(s[i]))) {
      std::size_t used = 0;
      out.push_back(std::stod(s.substr(i), &used));
      i += used;
    } else {
      ++i;
    }
  }
  return out;
}

struct Plot {
  std::string legend;
  std::vector<std::pair<double, double>> points;
};

std::vector<Plot> parse_plots(const std::string& figure) {
  std::vector<Plot> plots;
  for (std::size_t at = figure.find("\\addplot"); at != std::string::npos; at = figure.find("\\addplot", at + 1)) {
    const std::size_t coords = figure.find("coordinates", at);
    std::size_t end = 0;
    const std::string list = braced(figure, figure.find('{', coords), &end);
    Plot p;
    for (std::size_t i = list.find('('); i != std::string::npos; i = list.find('(', i + 1)) {
      const std::vector<double> xy = numbers_in(list.substr(i + 1, list.find(')', i) - i - 1));
      p.points.emplace_back(xy.at(0), xy.at(1));
    }
    p.legend = braced(figure, figure.find('{', figure.find("\\addlegendentry", end)));
    plots.push_back(p);
  }
  return plots;
}

// The environments `name` and `name*` in order.
std::vector<std::string> environments(const std::string& tex, const std::string& name) {
  std::vector<std::string> out;
  for (std::size_t at = tex.find("\\begin{" + name); at != std::string::npos;
       at = tex.find("\\begin{" + name, at + 1)) {
    const char next = tex[at + 7 + name.size()];
    if (next != '}' && next != '*') continue;  // \begin{tabular} is not \begin{table}
    out.push_back(tex.substr(at, tex.find("\\end{" + name, at) - at));
  }
  return out;
}

class PaperResultsTex : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::is_directory(paper_dir())) {
      GTEST_SKIP() << paper_dir() << " does not exist: the check against the paper's LaTeX is skipped";
    }
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(paper_dir())) {
      if (e.path().extension() == ".tex") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) GTEST_SKIP() << paper_dir() << " holds no .tex file";
    for (const fs::path& f : files) tex_ += testing::read_file_bytes(f);
    equations_ = equation_numbers(tex_);
    for (const std::string& block : environments(tex_, "table")) tables_.push_back(parse_table(block, equations_));
    figures_ = environments(tex_, "figure");
  }

  std::string tex_;
  std::map<std::string, int> equations_;
  std::vector<LatexTable> tables_;
  std::vector<std::string> figures_;
};

TEST_F(PaperResultsTex, TheEquationsAndTablesAreWhereTheCodeCitesThem) {
  // docs/losses.md and the code cite eq. (2) for the beta loss, (3) and its log-variance form
  // (4) for the learned weighting, (7) for the reprojection loss.
  EXPECT_EQ(equations_.at("eqn:loss1"), 2);
  EXPECT_EQ(equations_.at("eqn:loss4"), 3);
  EXPECT_EQ(equations_.at("eqn:loss5"), 4);
  EXPECT_EQ(equations_.at("eqn:loss_reproject"), 7);
  ASSERT_EQ(tables_.size(), 4u);
  EXPECT_EQ(tables_[0].columns.front(), "Dataset");
  EXPECT_EQ(tables_[1].columns.front(), "Loss function");
  EXPECT_EQ(tables_[3].columns.front(), "Method");
}

TEST_F(PaperResultsTex, EveryEntryIsTheCellItCites) {
  const PaperResults paper = read_paper_results(default_paper_results_path());
  ASSERT_FALSE(paper.entries.empty());
  std::set<std::string> cited;  // "table|row|column" of the cells cited
  std::size_t checked = 0;
  for (std::size_t i = 0; i < paper.entries.size(); ++i) {
    const PaperEntry& e = paper.entries[i];
    SCOPED_TRACE("entries[" + std::to_string(i) + "]: " + e.table + ", row '" + e.row + "', column '" + e.column + "'");
    if (e.table.rfind("Figure ", 0) == 0) {
      const std::size_t n = std::stoul(e.table.substr(7));
      ASSERT_LE(n, figures_.size());
      bool found = false;
      for (const Plot& p : parse_plots(figures_[n - 1])) {
        if (p.legend != e.row) continue;
        const std::vector<double> beta = numbers_in(e.column);
        ASSERT_EQ(beta.size(), 1u);
        ASSERT_TRUE(e.beta.has_value());
        EXPECT_EQ(*e.beta, beta[0]);
        for (const auto& [x, y] : p.points) {
          if (x != beta[0]) continue;
          EXPECT_EQ(*e.value, y);
          found = true;
        }
      }
      EXPECT_TRUE(found) << "no such point";
      cited.insert(e.table + "|" + e.row + "|" + e.column);
      ++checked;
      continue;
    }
    ASSERT_EQ(e.table.rfind("Table ", 0), 0u);
    const std::size_t n = std::stoul(e.table.substr(6));
    ASSERT_LE(n, tables_.size());
    const LatexTable& t = tables_[n - 1];
    const auto column = std::find(t.columns.begin(), t.columns.end(), e.column);
    ASSERT_NE(column, t.columns.end()) << "no such column";
    const auto row = std::find_if(t.rows.begin(), t.rows.end(), [&](const auto& r) { return r.first == e.row; });
    ASSERT_NE(row, t.rows.end()) << "no such row";
    const std::string cell = row->second.at(static_cast<std::size_t>(column - t.columns.begin()));
    cited.insert(e.table + "|" + e.row + "|" + e.column);
    ++checked;
    if (e.not_converged) {
      EXPECT_EQ(cell, "does not converge");
      continue;
    }
    if (e.text) {
      EXPECT_EQ(cell, *e.text);
      continue;
    }
    const std::vector<double> numbers = numbers_in(cell);
    ASSERT_FALSE(numbers.empty()) << "cell '" << cell << "' holds no number";
    double written = numbers.front();
    if (e.quantity == "median_rotation_deg" && numbers.size() == 2) written = numbers[1];  // "x m, q°"
    if (e.quantity == "accuracy") {
      EXPECT_NE(cell.find('%'), std::string::npos) << cell;
      EXPECT_NEAR(100 * *e.value, written, 1e-9) << cell;
      // The threshold is the column's "<2m, 5°".
      const std::vector<double> limits = numbers_in(e.column.substr(e.column.find('<')));
      ASSERT_GE(limits.size(), 2u);
      EXPECT_EQ(e.threshold->position_m, limits[0]);
      EXPECT_EQ(e.threshold->rotation_deg, limits[1]);
    } else {
      EXPECT_EQ(*e.value, written) << "cell '" << cell << "'";
    }
  }
  EXPECT_EQ(checked, paper.entries.size());

  // Every number of the tables and the figure is in the file.
  for (std::size_t n = 0; n < tables_.size(); ++n) {
    const std::string table = "Table " + std::to_string(n + 1);
    for (const auto& [label, cells] : tables_[n].rows) {
      for (std::size_t c = 1; c < cells.size(); ++c) {
        const bool number = std::any_of(cells[c].begin(), cells[c].end(), [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)); });
        if (!number && cells[c] != "does not converge") continue;
        EXPECT_EQ(cited.count(table + "|" + label + "|" + tables_[n].columns[c]), 1u)
            << table << ", row '" << label << "', column '" << tables_[n].columns[c] << "' (" << cells[c]
            << ") is not in evaluation/data/paper_results.json";
      }
    }
  }
  for (const Plot& p : parse_plots(figures_.at(1))) {
    for (const auto& [x, y] : p.points) {
      EXPECT_EQ(cited.count("Figure 2|" + p.legend + "|β = " + std::to_string(static_cast<int>(x))), 1u)
          << "Figure 2, " << p.legend << " at beta " << x;
    }
  }
}

}  // namespace
}  // namespace geomloss::evaluation
