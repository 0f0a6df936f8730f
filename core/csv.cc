#include "core/csv.h"

#include <charconv>
#include <cmath>
#include <algorithm>
#include <cstdlib>

#include "core/error.h"
#include "core/file_util.h"

namespace softik {
namespace {

bool IsSpace(char c) { return c == ' ' || c == '\t'; }

// Splits one line on commas; each field is trimmed of spaces and tabs, and its
// 1-based start column recorded. A field enclosed in double quotes (as R's
// write.csv and spreadsheets write them) may hold commas, and "" stands for
// one quote; the quotes are removed. Returns false, with *bad_col at the
// opening quote, when a quoted field is not closed.
bool SplitLine(std::string_view line, std::vector<std::string>* fields, std::vector<int>* cols,
               int* bad_col) {
  fields->clear();
  cols->clear();
  std::size_t i = 0;
  while (true) {
    const std::size_t start = i;
    while (i < line.size() && IsSpace(line[i])) ++i;
    std::string field;
    std::size_t col = i;
    if (i < line.size() && line[i] == '"') {
      const std::size_t open = i++;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          ++i;
          closed = true;
          break;
        }
        field += line[i++];
      }
      if (!closed) {
        *bad_col = static_cast<int>(open) + 1;
        return false;
      }
      // Anything after the closing quote up to the comma stays in the field,
      // so that it is reported rather than silently dropped.
      const std::size_t end = std::min(line.find(',', i), line.size());
      std::string_view rest = line.substr(i, end - i);
      while (!rest.empty() && IsSpace(rest.back())) rest.remove_suffix(1);
      if (!rest.empty()) field = std::string(line.substr(open, i - open)) + std::string(rest);
      i = end;
    } else {
      std::size_t end = std::min(line.find(',', i), line.size());
      std::size_t b = end;
      while (b > i && IsSpace(line[b - 1])) --b;
      field = std::string(line.substr(i, b - i));
      if (field.empty()) col = start;
      i = end;
    }
    fields->push_back(std::move(field));
    cols->push_back(static_cast<int>(col) + 1);
    if (i >= line.size()) break;
    ++i;  // the comma
  }
  return true;
}

// A field's text for an error message: quoted, control characters escaped,
// cut after 40 bytes, so that the message stays one short line.
std::string Quote(std::string_view field) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  for (std::size_t i = 0; i < field.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(field[i]);
    if (c < 0x20 || c == 0x7f) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 0xF];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (field.size() > kMax) out += "...";
  return out + "'";
}

// Parses a whole field as a double. A value too small to represent (1e-400)
// reads as the nearest double (0 or a subnormal); one too large (1e999) is
// out of range. Returns false with *overflow set for the latter.
bool ParseNumber(std::string_view v, double* value, bool* overflow) {
  *overflow = false;
  if (v.empty()) return false;
  auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), *value);
  if (ptr != v.data() + v.size()) return false;
  if (ec == std::errc()) return true;
  if (ec != std::errc::result_out_of_range) return false;
  const std::string text(v);
  *value = std::strtod(text.c_str(), nullptr);
  if (std::isfinite(*value) && std::fabs(*value) < 1.0) return true;  // underflow
  *overflow = true;
  return false;
}

bool IsBlank(std::string_view line) {
  for (char c : line) {
    if (!IsSpace(c)) return false;
  }
  return true;
}

}  // namespace

// Lines of a file read in blocks, or of a string: LF, CRLF or a lone CR
// (old Mac exports) end a line; a UTF-8 BOM at the start is skipped.
class CsvReader::Source {
 public:
  explicit Source(const std::string& path) : file_(std::make_unique<FileReader>(path)) {}
  explicit Source(std::string_view text) : text_(text) {}

  // The next line (valid until the next call); false at the end.
  bool NextLine(std::string_view* line) {
    if (file_ == nullptr) return NextFrom(text_, &text_pos_, true, line);
    while (true) {
      if (!NextFrom(buffer_, &pos_, eof_, line)) {
        if (eof_) return false;
      } else {
        return true;
      }
      Refill();
    }
  }

 private:
  // A line from `text` at *pos when one ends there (or `at_end` and text
  // remains); a '\r' ending the text counts only `at_end` (a '\n' may follow).
  bool NextFrom(std::string_view text, std::size_t* pos, bool at_end, std::string_view* line) {
    if (!bom_checked_) {
      if (text.size() - *pos < 3 && !at_end) return false;
      if (text.substr(*pos, 3) == "\xEF\xBB\xBF") *pos += 3;
      bom_checked_ = true;
    }
    if (*pos >= text.size()) return false;
    std::size_t nl = text.find_first_of("\r\n", *pos);
    if (nl == std::string_view::npos || (nl + 1 == text.size() && text[nl] == '\r' && !at_end)) {
      if (!at_end) return false;
      if (nl == std::string_view::npos) nl = text.size();
    }
    *line = text.substr(*pos, nl - *pos);
    *pos = nl + 1;
    if (nl + 1 < text.size() && text[nl] == '\r' && text[nl + 1] == '\n') ++*pos;
    return true;
  }

  void Refill() {
    buffer_.erase(0, std::min(pos_, buffer_.size()));
    pos_ = 0;
    const std::size_t used = buffer_.size();
    const std::size_t want = std::max<std::size_t>(kBlock, used);  // a long line doubles it
    buffer_.resize(used + want);
    const std::size_t n = file_->Read(buffer_.data() + used, want);
    buffer_.resize(used + n);
    if (n == 0) eof_ = true;
  }

  static constexpr std::size_t kBlock = 1 << 16;
  std::unique_ptr<FileReader> file_;
  std::string buffer_;
  std::size_t pos_ = 0;
  bool eof_ = false;
  std::string_view text_;
  std::size_t text_pos_ = 0;
  bool bom_checked_ = false;
  int line_no_ = 0;
  friend class CsvReader;
};

CsvReader::CsvReader(const std::string& path) : source_(std::make_unique<Source>(path)) {
  ReadHeader(path);
}

CsvReader::CsvReader(const std::string& path, std::string_view text)
    : source_(std::make_unique<Source>(text)) {
  ReadHeader(path);
}

void CsvReader::ReadHeader(const std::string& path) {
  path_ = path;
  Row row;
  if (!NextFields(&row)) throw FileError(path, 1, 1, "empty file: no header line");
  // Empty or repeated names (a spreadsheet's stray columns) are kept: a
  // column nobody asks for is ignored, and Find() refuses a repeated name.
  header_ = std::move(row.fields);
  header_cols_ = std::move(row.cols);
  header_line_ = row.line;
}

CsvReader::~CsvReader() = default;

bool CsvReader::NextFields(Row* row) {
  std::string_view line;
  while (source_->NextLine(&line)) {
    const int line_no = ++source_->line_no_;
    std::size_t first = 0;
    while (first < line.size() && IsSpace(line[first])) ++first;
    if (first < line.size() && line[first] == '#') {
      std::string_view c = line.substr(first + 1);
      if (!c.empty() && c.front() == ' ') c.remove_prefix(1);
      comments_.emplace_back(c);
      continue;
    }
    if (IsBlank(line)) continue;
    int bad_col = 0;
    if (!SplitLine(line, &row->fields, &row->cols, &bad_col)) {
      throw FileError(path_, line_no, bad_col, "quoted field without its closing quote");
    }
    row->line = line_no;
    if (!header_.empty() && row->fields.size() != header_.size()) {
      const int col = row->fields.size() > header_.size()
                          ? row->cols[header_.size()]
                          : static_cast<int>(line.size()) + 1;
      throw FileError(path_, line_no, col,
                      "expected " + std::to_string(header_.size()) + " fields, found " +
                          std::to_string(row->fields.size()));
    }
    return true;
  }
  return false;
}

bool CsvReader::Next(Row* row) {
  if (!NextFields(row)) return false;
  ++rows_read_;
  return true;
}

CsvTable CsvTable::ReadAll(CsvReader& reader) {
  CsvTable t;
  Row row;
  while (reader.Next(&row)) t.rows_.push_back(row);
  static_cast<CsvHeader&>(t) = static_cast<const CsvHeader&>(reader);
  return t;
}

CsvTable CsvTable::Read(const std::string& path) {
  CsvReader reader(path);
  return ReadAll(reader);
}

CsvTable CsvTable::Parse(const std::string& path, std::string_view text) {
  CsvReader reader(path, text);
  return ReadAll(reader);
}

int CsvHeader::Find(std::string_view name) const {
  int found = -1;
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] != name) continue;
    if (found >= 0) {
      throw FileError(path_, header_line_, header_cols_[i], "duplicate column " + Quote(header_[i]));
    }
    found = static_cast<int>(i);
  }
  return found;
}

int CsvHeader::Require(std::string_view name) const {
  const int i = Find(name);
  if (i < 0) {
    std::string hint;
    if (header_.size() == 1 && header_[0].find_first_of(";\t|") != std::string::npos) {
      hint = " (the header is one column " + Quote(header_[0]) + "; fields are separated by ',')";
    }
    throw FileError(path_, header_line_, 1,
                    "missing required column '" + std::string(name) + "'" + hint);
  }
  return i;
}

double CsvHeader::Number(const Row& row, int col) const {
  const std::string& s = row.fields[col];
  std::string_view v = s;
  if (!v.empty() && v.front() == '+') v.remove_prefix(1);
  double value = 0.0;
  bool overflow = false;
  const bool parsed = ParseNumber(v, &value, &overflow);
  if (!parsed || !std::isfinite(value)) {
    const std::string why = parsed || overflow ? "is not finite" : "is not a number";
    throw FileError(path_, row.line, row.cols[col],
                    "column " + Quote(header_[col]) + ": " + Quote(s) + " " + why);
  }
  return value;
}

long CsvHeader::Integer(const Row& row, int col) const {
  const double v = Number(row, col);
  if (v != std::floor(v) || std::fabs(v) > 1e15) {
    throw FileError(path_, row.line, row.cols[col],
                    "column " + Quote(header_[col]) + ": " + Quote(row.fields[col]) +
                        " is not an integer");
  }
  return static_cast<long>(v);
}

CsvWriter::CsvWriter(std::vector<std::string> header) : header_(std::move(header)) {}

void CsvWriter::Comment(const std::string& text) {
  // A line break would end the comment and start a row: it becomes a space,
  // so every file written reads back.
  std::string line = text;
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  comments_.push_back(std::move(line));
}

CsvWriter& CsvWriter::Add(double value) { return Add(std::string_view(FormatDouble(value))); }

CsvWriter& CsvWriter::Add(long value) { return Add(std::string_view(std::to_string(value))); }

CsvWriter& CsvWriter::Add(std::string_view text) {
  if (fields_in_row_ > 0) body_ += ',';
  body_ += text;
  ++fields_in_row_;
  return *this;
}

void CsvWriter::EndRow() {
  if (fields_in_row_ != header_.size()) {
    throw RuntimeError("CSV row has " + std::to_string(fields_in_row_) + " fields, header has " +
                       std::to_string(header_.size()));
  }
  body_ += '\n';
  fields_in_row_ = 0;
}

std::string CsvWriter::str() const {
  std::string out;
  for (const auto& c : comments_) out += "# " + c + "\n";
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (i) out += ',';
    out += header_[i];
  }
  out += '\n';
  out += body_;
  return out;
}

void CsvWriter::Save(const std::string& path) const { WriteFileAtomic(path, str()); }

}  // namespace softik
