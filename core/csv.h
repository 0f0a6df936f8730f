// Reading and writing DATA.md's CSV: one header line, '#' comment lines, rows.
// CsvTable tolerates CRLF, a UTF-8 BOM, blank lines and spaces around fields,
// and reports every fault as "file:line:col: ...". CsvWriter formats numbers
// in their shortest round-trip form, so outputs are byte-reproducible.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace softik {

class CsvTable {
 public:
  struct Row {
    int line = 0;                     // 1-based line number in the file
    std::vector<std::string> fields;  // trimmed
    std::vector<int> cols;            // 1-based character column of each field
  };

  // Reads `path`; throws an input Error if it cannot be opened, has no header,
  // or a row whose field count differs from the header's. Empty or repeated
  // column names are kept (columns nobody asks for are ignored); Find() and
  // Require() refuse a repeated name.
  static CsvTable Read(const std::string& path);
  // Parses `text` as if read from a file called `path`.
  static CsvTable Parse(const std::string& path, std::string_view text);

  const std::string& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }
  const std::vector<Row>& rows() const { return rows_; }
  // Comment lines with the leading '#' and one following space removed.
  const std::vector<std::string>& comments() const { return comments_; }

  // Index of column `name`, or -1 when absent; throws "file:line:col:
  // duplicate column" when the header names it twice.
  int Find(std::string_view name) const;
  // Index of column `name`; throws "file:line:1: missing required column".
  int Require(std::string_view name) const;
  // The finite number in field `col` of `row`; throws naming line and column.
  double Number(const Row& row, int col) const;
  // Number() that must also be an integer.
  long Integer(const Row& row, int col) const;

 private:
  std::string path_;
  int header_line_ = 0;
  std::vector<std::string> header_;
  std::vector<int> header_cols_;  // 1-based column of each header field
  std::vector<Row> rows_;
  std::vector<std::string> comments_;
};

class CsvWriter {
 public:
  explicit CsvWriter(std::vector<std::string> header);
  // A '# text' line; comments go before the header.
  void Comment(const std::string& text);
  CsvWriter& Add(double value);
  CsvWriter& Add(long value);
  CsvWriter& Add(int value) { return Add(static_cast<long>(value)); }
  CsvWriter& Add(std::string_view text);
  // Ends the current row; throws a runtime Error if its field count is wrong.
  void EndRow();
  // The whole file's text.
  std::string str() const;
  // Writes atomically (core/file_util.h).
  void Save(const std::string& path) const;

 private:
  std::vector<std::string> header_;
  std::vector<std::string> comments_;
  std::string body_;
  std::size_t fields_in_row_ = 0;
};

// Shortest text that reads back as the same double ("0.1", "200", "-1e-05").
std::string FormatDouble(double value);

}  // namespace softik
