// index.md and the self-contained index.html (report.h).
#include "geomloss/evaluation/report.h"
#include "geomloss/util/text_files.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace geomloss::evaluation {

namespace fs = std::filesystem;

namespace {

// A link target relative to the report directory (figures and tables live under it).
std::string link_to(const fs::path& file, const fs::path& report_dir) {
  return fs::relative(file, report_dir).generic_string();
}

std::string markdown_figure(const ReportFigure& f, const fs::path& dir) {
  return "### " + f.caption + "\n\n![" + f.caption + "](" + link_to(f.files.png, dir) + ")\n\n[SVG](" +
         link_to(f.files.svg, dir) + "), [gnuplot script](" + link_to(f.files.script, dir) + ")\n\n";
}

std::string html_figure(const ReportFigure& f) {
  return "<figure>\n<img alt=\"" + html_escape(f.caption) + "\" src=\"data:image/png;base64," +
         base64_encode(util::read_text(f.files.png)) + "\">\n<figcaption>" + html_escape(f.caption) +
         "</figcaption>\n</figure>\n";
}

std::string markdown_index(const Report& report, const fs::path& dir) {
  std::string md = "# " + report.title + "\n\n";
  for (const ReportTable& t : report.headline) {
    md += to_markdown(t.table) + "\nFiles: [Markdown](" + t.stem + ".md), [CSV](" + t.stem + ".csv)\n\n";
  }
  for (const ReportFigure& f : report.key_figures) md += markdown_figure(f, dir);
  for (const ReportSection& sec : report.preface) {
    md += "## " + sec.heading + "\n\n";
    for (const std::string& para : sec.paragraphs) md += para + "\n\n";
  }
  md += "## Tables\n\n";
  for (const ReportTable& t : report.tables) {
    md += to_markdown(t.table);
    md += "\nFiles: [Markdown](" + t.stem + ".md), [LaTeX](" + t.stem + ".tex), [CSV](" + t.stem +
          ".csv)\n\n";
  }
  if (report.tables.empty()) md += "No tables.\n\n";
  md += "## Plots\n\n";
  for (const ReportFigure& f : report.figures) md += markdown_figure(f, dir);
  if (report.figures.empty()) md += "No plots.\n\n";
  if (!report.messages.empty()) {
    md += "## Notes\n\n";
    for (const std::string& m : report.messages) md += "- " + m + "\n";
    md += "\n";
  }
  if (!report.sources.empty()) {
    md += "## Evaluations\n\n";
    for (const std::string& s : report.sources) md += "- `" + shown_path(s, dir) + "`\n";
    md += "\n";
  }
  for (const ReportSection& sec : report.appendix) {
    md += "## " + sec.heading + "\n\n";
    for (const std::string& para : sec.paragraphs) md += "- " + para + "\n";
    md += "\n";
  }
  return md;
}

std::string html_index(const Report& report, const fs::path& dir) {
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<title>" + html_escape(report.title) + "</title>\n"
      "<style>\n"
      "body { font-family: sans-serif; margin: 2em; max-width: 80em; }\n"
      "table { border-collapse: collapse; margin: 1em 0; }\n"
      "caption { font-weight: bold; text-align: left; padding-bottom: 0.3em; }\n"
      "th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; }\n"
      "th:first-child, td:first-child { text-align: left; }\n"
      "p.note { font-size: 85%; color: #444; }\n"
      "figure { margin: 1.5em 0; } img { max-width: 100%; height: auto; }\n"
      "details { margin: 1em 0; } summary { font-weight: bold; cursor: pointer; }\n"
      "</style>\n</head>\n<body>\n"
      "<h1>" + html_escape(report.title) + "</h1>\n";
  for (const ReportTable& t : report.headline) html += to_html(t.table);
  for (const ReportFigure& f : report.key_figures) html += html_figure(f);
  for (const ReportSection& sec : report.preface) {
    html += "<h2>" + html_escape(sec.heading) + "</h2>\n";
    for (const std::string& para : sec.paragraphs) html += "<p>" + html_escape(para) + "</p>\n";
  }
  html += "<h2>Tables</h2>\n";
  for (const ReportTable& t : report.tables) html += to_html(t.table);
  if (report.tables.empty()) html += "<p>No tables.</p>\n";
  html += "<h2>Plots</h2>\n";
  for (const ReportFigure& f : report.figures) html += html_figure(f);
  if (report.figures.empty()) html += "<p>No plots.</p>\n";
  if (!report.messages.empty()) {
    html += "<h2>Notes</h2>\n<ul>\n";
    for (const std::string& m : report.messages) html += "<li>" + html_escape(m) + "</li>\n";
    html += "</ul>\n";
  }
  if (!report.sources.empty()) {
    html += "<details>\n<summary>Evaluations</summary>\n<ul>\n";
    for (const std::string& s : report.sources) html += "<li><code>" + html_escape(shown_path(s, dir)) + "</code></li>\n";
    html += "</ul>\n</details>\n";
  }
  for (const ReportSection& sec : report.appendix) {
    html += "<details>\n<summary>" + html_escape(sec.heading) + "</summary>\n<ul>\n";
    for (const std::string& para : sec.paragraphs) html += "<li>" + html_escape(para) + "</li>\n";
    html += "</ul>\n</details>\n";
  }
  return html + "</body>\n</html>\n";
}

}  // namespace

std::string base64_encode(const std::string& bytes) {
  static const char* const kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 |
                       static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 |
                       (two ? static_cast<unsigned char>(bytes[i + 1]) << 8 : 0u);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += two ? kAlphabet[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

void write_report_index(const Report& report, const fs::path& report_dir) {
  fs::create_directories(report_dir);
  util::write_text(report_dir / "index.md", markdown_index(report, report_dir));
  util::write_text(report_dir / "index.html", html_index(report, report_dir));
}

std::string shown_path(const std::string& path, const fs::path& report_dir) {
  const fs::path p(path);
  if (!p.is_absolute()) return path;
  const fs::path rel = p.lexically_relative(report_dir);
  return rel.empty() || *rel.begin() == ".." ? path : rel.generic_string();
}

}  // namespace geomloss::evaluation
