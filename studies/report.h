// The study report as data (sections of paragraphs, lists, tables and
// figures; Table 1; the metrics) and the reporters that render it: Markdown
// (report.md, figures linked), self-contained HTML (report.html, figures
// embedded as base64 SVG), CSV (table1.csv) and JSON (metrics.json). Every
// reporter is a pure function of the report, checked by golden tests.
//
//   auto md = MakeReporter("markdown");
//   WriteFileAtomic(dir + "/" + md->file_name(), md->Render(report));
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/format.h"
#include "studies/table1.h"

namespace softik {

struct ReportTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // each as long as header
};

struct ReportFigure {
  std::string id;       // "fig5"; blocks refer to it
  std::string file;     // path relative to the report ("figures/fig5.svg")
  std::string caption;  // plain text
  std::string svg;      // the figure's SVG document
};

// Text is plain; `code` in backquotes is rendered as code by every reporter.
struct ReportBlock {
  enum class Kind { kParagraph, kList, kTable, kFigure, kCode };
  Kind kind = Kind::kParagraph;
  std::string text;                // paragraph, code, or the figure id
  std::vector<std::string> items;  // list items
  ReportTable table;
};

struct ReportSection {
  std::string title;
  std::vector<ReportBlock> blocks;

  ReportSection& Paragraph(std::string text);
  ReportSection& List(std::vector<std::string> items);
  ReportSection& Table(ReportTable table);
  ReportSection& Figure(std::string id);
  ReportSection& Code(std::string text);
};

struct StudyReport {
  std::string title;
  std::vector<ReportSection> sections;
  std::vector<ReportFigure> figures;
  std::vector<Table1Row> table1;
  nlohmann::ordered_json metrics = nlohmann::ordered_json::object();

  // The figure with `id`; throws a runtime Error if there is none.
  const ReportFigure& FindFigure(const std::string& id) const;
};

class Reporter {
 public:
  virtual ~Reporter() = default;
  // "report.md", "report.html", "table1.csv", "metrics.json".
  virtual std::string file_name() const = 0;
  // The whole file's text. Throws a runtime Error if a block names a figure
  // the report lacks or a table row has the wrong width.
  virtual std::string Render(const StudyReport& report) const = 0;
};

// "markdown", "html", "csv", "json"; throws an input Error otherwise.
std::unique_ptr<Reporter> MakeReporter(std::string_view format);
// Every format MakeReporter knows, in a fixed order.
std::vector<std::string> ReporterFormats();

// RFC 4648 base64.
std::string Base64(std::string_view bytes);
// &, <, >, " and ' escaped.
std::string HtmlEscape(std::string_view text);

}  // namespace softik
