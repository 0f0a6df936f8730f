#include "studies/report.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>

#include "core/error.h"

namespace softik {
namespace {

void CheckTable(const ReportTable& t) {
  for (const auto& row : t.rows) {
    if (row.size() != t.header.size()) {
      throw RuntimeError("report table row has " + std::to_string(row.size()) +
                         " cells for a header of " + std::to_string(t.header.size()));
    }
  }
}

// Splits `text` on backquotes: even pieces are text, odd pieces are code.
std::vector<std::string> SplitCode(const std::string& text) {
  std::vector<std::string> out(1);
  for (char c : text) {
    if (c == '`') out.emplace_back();
    else out.back() += c;
  }
  if (out.size() % 2 == 0) {  // unbalanced: the last backquote was literal
    out[out.size() - 2] += "`" + out.back();
    out.pop_back();
  }
  return out;
}

// Text outside code: "**" pairs mark bold (an unpaired one is literal).
std::string HtmlText(const std::string& text) {
  std::vector<std::string> parts(1);
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text.compare(i, 2, "**") == 0) {
      parts.emplace_back();
      ++i;
    } else {
      parts.back() += text[i];
    }
  }
  if (parts.size() % 2 == 0) {
    parts[parts.size() - 2] += "**" + parts.back();
    parts.pop_back();
  }
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    out += i % 2 ? "<strong>" + HtmlEscape(parts[i]) + "</strong>" : HtmlEscape(parts[i]);
  }
  return out;
}

std::string HtmlInline(const std::string& text) {
  const auto parts = SplitCode(text);
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    out += i % 2 ? "<code>" + HtmlEscape(parts[i]) + "</code>" : HtmlText(parts[i]);
  }
  return out;
}

std::string MarkdownCell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += "\\|";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out;
}

class MarkdownReporter final : public Reporter {
 public:
  std::string file_name() const override { return "report.md"; }
  std::string Render(const StudyReport& report) const override {
    std::string out = "# " + report.title + "\n";
    for (const auto& s : report.sections) {
      out += "\n## " + s.title + "\n";
      for (const auto& b : s.blocks) {
        out += "\n";
        switch (b.kind) {
          case ReportBlock::Kind::kParagraph:
            out += b.text + "\n";
            break;
          case ReportBlock::Kind::kList:
            for (const auto& item : b.items) out += "- " + item + "\n";
            break;
          case ReportBlock::Kind::kCode:
            out += "```\n" + b.text + (b.text.empty() || b.text.back() != '\n' ? "\n" : "") +
                   "```\n";
            break;
          case ReportBlock::Kind::kTable: {
            CheckTable(b.table);
            std::string sep = "|";
            out += "|";
            for (const auto& h : b.table.header) {
              out += " " + MarkdownCell(h) + " |";
              sep += "---|";
            }
            out += "\n" + sep + "\n";
            for (const auto& row : b.table.rows) {
              out += "|";
              for (const auto& cell : row) out += " " + MarkdownCell(cell) + " |";
              out += "\n";
            }
            break;
          }
          case ReportBlock::Kind::kFigure: {
            const ReportFigure& f = report.FindFigure(b.text);
            out += "![" + MarkdownCell(f.caption) + "](" + f.file + ")\n\n*" + f.caption + "*\n";
            break;
          }
        }
      }
    }
    return out;
  }
};

class HtmlReporter final : public Reporter {
 public:
  std::string file_name() const override { return "report.html"; }
  std::string Render(const StudyReport& report) const override {
    std::string out =
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
        "<title>" + HtmlEscape(report.title) + "</title>\n"
        "<style>\n"
        "body{font-family:\"DejaVu Sans\",Arial,sans-serif;max-width:960px;margin:2em auto;"
        "padding:0 1em;line-height:1.45;color:#222}\n"
        "table{border-collapse:collapse;margin:1em 0}\n"
        "th,td{border:1px solid #bbb;padding:0.25em 0.6em;text-align:left}\n"
        "th{background:#eee}\n"
        "figure{margin:1.5em 0}\nfigure img{max-width:100%;height:auto;border:1px solid #ddd}\n"
        "figcaption{font-style:italic;margin-top:0.3em}\n"
        "code,pre{font-family:\"DejaVu Sans Mono\",monospace;background:#f4f4f4}\n"
        "pre{padding:0.6em;overflow-x:auto}\n"
        "</style>\n</head>\n<body>\n"
        "<h1>" + HtmlEscape(report.title) + "</h1>\n";
    for (const auto& s : report.sections) {
      out += "<section>\n<h2>" + HtmlEscape(s.title) + "</h2>\n";
      for (const auto& b : s.blocks) {
        switch (b.kind) {
          case ReportBlock::Kind::kParagraph:
            out += "<p>" + HtmlInline(b.text) + "</p>\n";
            break;
          case ReportBlock::Kind::kList:
            out += "<ul>\n";
            for (const auto& item : b.items) out += "<li>" + HtmlInline(item) + "</li>\n";
            out += "</ul>\n";
            break;
          case ReportBlock::Kind::kCode:
            out += "<pre><code>" + HtmlEscape(b.text) + "</code></pre>\n";
            break;
          case ReportBlock::Kind::kTable:
            CheckTable(b.table);
            out += "<table>\n<thead><tr>";
            for (const auto& h : b.table.header) out += "<th>" + HtmlInline(h) + "</th>";
            out += "</tr></thead>\n<tbody>\n";
            for (const auto& row : b.table.rows) {
              out += "<tr>";
              for (const auto& cell : row) out += "<td>" + HtmlInline(cell) + "</td>";
              out += "</tr>\n";
            }
            out += "</tbody>\n</table>\n";
            break;
          case ReportBlock::Kind::kFigure: {
            const ReportFigure& f = report.FindFigure(b.text);
            out += "<figure id=\"" + HtmlEscape(f.id) + "\">\n<img alt=\"" + HtmlEscape(f.caption) +
                   "\" src=\"data:image/svg+xml;base64," + Base64(f.svg) +
                   "\">\n<figcaption>" + HtmlInline(f.caption) + "</figcaption>\n</figure>\n";
            break;
          }
        }
      }
      out += "</section>\n";
    }
    out += "</body>\n</html>\n";
    return out;
  }
};

class CsvReporter final : public Reporter {
 public:
  std::string file_name() const override { return "table1.csv"; }
  std::string Render(const StudyReport& report) const override {
    return FormatTable1Csv(report.table1);
  }
};

class JsonReporter final : public Reporter {
 public:
  std::string file_name() const override { return "metrics.json"; }
  std::string Render(const StudyReport& report) const override {
    return report.metrics.dump(2) + "\n";
  }
};

using ReporterFactory = std::function<std::unique_ptr<Reporter>()>;

const std::vector<std::pair<std::string, ReporterFactory>>& Factories() {
  static const std::vector<std::pair<std::string, ReporterFactory>> f = {
      {"markdown", [] { return std::make_unique<MarkdownReporter>(); }},
      {"html", [] { return std::make_unique<HtmlReporter>(); }},
      {"csv", [] { return std::make_unique<CsvReporter>(); }},
      {"json", [] { return std::make_unique<JsonReporter>(); }},
  };
  return f;
}

}  // namespace

ReportSection& ReportSection::Paragraph(std::string text) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::kParagraph;
  b.text = std::move(text);
  blocks.push_back(std::move(b));
  return *this;
}

ReportSection& ReportSection::List(std::vector<std::string> items) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::kList;
  b.items = std::move(items);
  blocks.push_back(std::move(b));
  return *this;
}

ReportSection& ReportSection::Table(ReportTable table) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::kTable;
  b.table = std::move(table);
  blocks.push_back(std::move(b));
  return *this;
}

ReportSection& ReportSection::Figure(std::string id) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::kFigure;
  b.text = std::move(id);
  blocks.push_back(std::move(b));
  return *this;
}

ReportSection& ReportSection::Code(std::string text) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::kCode;
  b.text = std::move(text);
  blocks.push_back(std::move(b));
  return *this;
}

const ReportFigure& StudyReport::FindFigure(const std::string& id) const {
  for (const auto& f : figures) {
    if (f.id == id) return f;
  }
  throw RuntimeError("report refers to a figure '" + id + "' it does not hold");
}

std::unique_ptr<Reporter> MakeReporter(std::string_view format) {
  for (const auto& [name, make] : Factories()) {
    if (name == format) return make();
  }
  throw InputError("unknown report format '" + std::string(format) +
                   "' (markdown, html, csv, json)");
}

std::vector<std::string> ReporterFormats() {
  std::vector<std::string> out;
  for (const auto& f : Factories()) out.push_back(f.first);
  return out;
}

std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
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
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 |
                       static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += '=';
  }
  return out;
}

std::string HtmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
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

}  // namespace softik
