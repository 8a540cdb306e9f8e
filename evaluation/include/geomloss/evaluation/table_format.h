// A small table model and its Markdown, LaTeX and CSV renderings. Builders (tables.h) fill
// each cell once with its text for every format, so the three files cannot disagree.
#pragma once

#include <string>
#include <vector>

namespace geomloss::evaluation {

struct TableCell {
  std::string text;   // Markdown (UTF-8, e.g. "1.19°")
  std::string latex;  // LaTeX source (escaped, e.g. "1.19$^\circ$")
  // Plain values for scripts (numbers with %.9g, no units). A cell may stand for several CSV
  // fields (a combined "x m, q°" cell is two numbers); every row must give as many fields as
  // the header does.
  std::vector<std::string> csv;
  int span = 1;       // columns covered: LaTeX uses \multicolumn, Markdown repeats the text
};

// A cell that reads the same in every format (LaTeX-escaped for the LaTeX one), one CSV field.
TableCell plain_cell(const std::string& text);

struct Table {
  std::string title;
  std::vector<TableCell> header;
  std::vector<std::vector<TableCell>> rows;  // each row's spans sum to header.size()
  std::vector<std::string> notes;            // printed under the table (Markdown, LaTeX)
};

// "### title", a GitHub pipe table, and the notes as "_note_" lines. '|' in cells escaped.
std::string to_markdown(const Table& table);
// A table environment holding a tabular (l then c columns, \hline rules), the title as
// caption and the notes as a footnotesize paragraph.
std::string to_latex(const Table& table);
// An HTML <table> (the title as <caption>, notes as <p class="note"> after it; text escaped).
std::string to_html(const Table& table);
// RFC 4180 CSV of the header's and rows' csv fields (no title, no notes).
std::string to_csv(const Table& table);

// LaTeX special characters escaped (& % $ # _ { } ~ ^ \).
std::string latex_escape(const std::string& text);
// latex_escape, then the paper's symbols as LaTeX that needs no package: σ β ² ³ ° ↦ × ç.
std::string latex_text(const std::string& text);
// & < > " ' escaped for HTML text and attribute values.
std::string html_escape(const std::string& text);

}  // namespace geomloss::evaluation
