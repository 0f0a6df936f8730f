#include "core/csv.h"

#include <charconv>
#include <cmath>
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

CsvTable CsvTable::Read(const std::string& path) {
  return Parse(path, ReadFileOrThrow(path));
}

CsvTable CsvTable::Parse(const std::string& path, std::string_view text) {
  CsvTable t;
  t.path_ = path;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  int line_no = 0;
  std::size_t pos = 0;
  std::vector<std::string> fields;
  std::vector<int> cols;
  while (pos < text.size()) {
    // Lines end in LF, CRLF or a lone CR (old Mac exports).
    std::size_t nl = text.find_first_of("\r\n", pos);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (nl + 1 < text.size() && text[nl] == '\r' && text[nl + 1] == '\n') ++pos;
    ++line_no;
    std::size_t first = 0;
    while (first < line.size() && IsSpace(line[first])) ++first;
    if (first < line.size() && line[first] == '#') {
      std::string_view c = line.substr(first + 1);
      if (!c.empty() && c.front() == ' ') c.remove_prefix(1);
      t.comments_.emplace_back(c);
      continue;
    }
    if (IsBlank(line)) continue;
    int bad_col = 0;
    if (!SplitLine(line, &fields, &cols, &bad_col)) {
      throw FileError(path, line_no, bad_col, "quoted field without its closing quote");
    }
    if (t.header_.empty()) {
      // Empty or repeated names (a spreadsheet's stray columns) are kept: a
      // column nobody asks for is ignored, and Find() refuses a repeated name.
      t.header_ = fields;
      t.header_cols_ = cols;
      t.header_line_ = line_no;
      continue;
    }
    if (fields.size() != t.header_.size()) {
      const int col = fields.size() > t.header_.size()
                          ? cols[t.header_.size()]
                          : static_cast<int>(line.size()) + 1;
      throw FileError(path, line_no, col,
                      "expected " + std::to_string(t.header_.size()) + " fields, found " +
                          std::to_string(fields.size()));
    }
    t.rows_.push_back(Row{line_no, fields, cols});
  }
  if (t.header_.empty()) throw FileError(path, 1, 1, "empty file: no header line");
  return t;
}

int CsvTable::Find(std::string_view name) const {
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

int CsvTable::Require(std::string_view name) const {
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

double CsvTable::Number(const Row& row, int col) const {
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

long CsvTable::Integer(const Row& row, int col) const {
  const double v = Number(row, col);
  if (v != std::floor(v) || std::fabs(v) > 1e15) {
    throw FileError(path_, row.line, row.cols[col],
                    "column " + Quote(header_[col]) + ": " + Quote(row.fields[col]) +
                        " is not an integer");
  }
  return static_cast<long>(v);
}

std::string FormatDouble(double value) {
  if (value == 0.0) return "0";  // also folds -0
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, r.ptr);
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
