// Reading and writing DATA.md's CSV: one header line, '#' comment lines, rows.
// CsvTable (whole files) and CsvReader (row by row) tolerate CRLF, a UTF-8
// BOM, blank lines and spaces around fields, and report every fault as
// "file:line:col: ...". CsvWriter formats numbers
// in their shortest round-trip form, so outputs are byte-reproducible.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/format.h"

namespace softik {

// The header of a CSV file and the checks on its fields, shared by the
// whole-file CsvTable and the streaming CsvReader.
class CsvHeader {
 public:
  struct Row {
    int line = 0;                     // 1-based line number in the file
    std::vector<std::string> fields;  // trimmed
    std::vector<int> cols;            // 1-based character column of each field
  };

  const std::string& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }
  // Comment lines (so far, for a CsvReader) with the leading '#' and one
  // following space removed.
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

 protected:
  std::string path_;
  int header_line_ = 0;
  std::vector<std::string> header_;
  std::vector<int> header_cols_;  // 1-based column of each header field
  std::vector<std::string> comments_;
};

// Reads a CSV file row by row without holding it, so that a file of millions
// of rows costs memory only for what the caller keeps, and a fault is
// reported as soon as its line is read. Same rules and messages as CsvTable.
//
//   CsvReader r("samples.csv");        // reads up to the header
//   const int c = r.Require("p1_kpa");
//   CsvReader::Row row;
//   while (r.Next(&row)) use(r.Number(row, c));
class CsvReader : public CsvHeader {
 public:
  // Opens `path` (a regular file only, core/file_util.h) and reads up to and
  // including the header; throws an input Error if it cannot be opened or
  // has no header.
  explicit CsvReader(const std::string& path);
  // Reads `text` as if read from a file called `path`.
  CsvReader(const std::string& path, std::string_view text);
  ~CsvReader();
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;

  // The next data row into `row` (its vectors reused); false at the end of
  // the file. Throws an input Error "file:line:col: ..." for a row whose
  // field count differs from the header's or an unclosed quote.
  bool Next(Row* row);
  // Data rows returned so far.
  std::size_t rows_read() const { return rows_read_; }

 private:
  class Source;
  // Reads up to and including the header line of the file called `path`.
  void ReadHeader(const std::string& path);
  // The next line that is not a comment or blank, split; false at the end.
  bool NextFields(Row* row);

  std::unique_ptr<Source> source_;
  std::size_t rows_read_ = 0;
};

class CsvTable : public CsvHeader {
 public:
  // Reads `path`; throws an input Error if it cannot be opened, has no header,
  // or a row whose field count differs from the header's. Empty or repeated
  // column names are kept (columns nobody asks for are ignored); Find() and
  // Require() refuse a repeated name.
  static CsvTable Read(const std::string& path);
  // Parses `text` as if read from a file called `path`.
  static CsvTable Parse(const std::string& path, std::string_view text);

  const std::vector<Row>& rows() const { return rows_; }

 private:
  static CsvTable ReadAll(CsvReader& reader);
  std::vector<Row> rows_;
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


}  // namespace softik
