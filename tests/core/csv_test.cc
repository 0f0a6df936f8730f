#include "core/csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "test_util.h"

namespace softik {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    const CsvTable t = CsvTable::Parse("f.csv", text);
    for (const auto& row : t.rows()) {
      for (std::size_t c = 0; c < row.fields.size(); ++c) t.Number(row, static_cast<int>(c));
    }
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    return e.what();
  }
  return "";
}

TEST(CsvTable, ToleratesBomCrlfCommentsSpacesAndBlankLines) {
  const CsvTable t = CsvTable::Parse(
      "f.csv", "\xEF\xBB\xBF# source: sim\r\n a , b \r\n\r\n 1 ,2\r\n# mid\r\n3, 4 \r\n\r\n\r\n");
  ASSERT_EQ(t.header().size(), 2u);
  EXPECT_EQ(t.header()[0], "a");
  EXPECT_EQ(t.header()[1], "b");
  ASSERT_EQ(t.rows().size(), 2u);
  EXPECT_EQ(t.Number(t.rows()[0], 0), 1.0);
  EXPECT_EQ(t.Number(t.rows()[1], 1), 4.0);
  EXPECT_EQ(t.rows()[1].line, 6);
  ASSERT_EQ(t.comments().size(), 2u);
  EXPECT_EQ(t.comments()[0], "source: sim");
}

TEST(CsvTable, NamesFileLineAndColumnOfBadNumbers) {
  EXPECT_EQ(ErrorOf("a,b\n1,x2\n"), "f.csv:2:3: column 'b': 'x2' is not a number");
  EXPECT_EQ(ErrorOf("a,b\n1,  nan\n"), "f.csv:2:5: column 'b': 'nan' is not finite");
  EXPECT_EQ(ErrorOf("a,b\ninf,1\n"), "f.csv:2:1: column 'a': 'inf' is not finite");
  EXPECT_EQ(ErrorOf("a,b\n1e999,1\n"), "f.csv:2:1: column 'a': '1e999' is not finite");
  EXPECT_EQ(ErrorOf("a,b\n1,\n"), "f.csv:2:3: column 'b': '' is not a number");
  EXPECT_EQ(ErrorOf("a,b\n1,2 3\n"), "f.csv:2:3: column 'b': '2 3' is not a number");
}

TEST(CsvTable, RejectsWrongFieldCountDuplicateColumnsAndEmptyFiles) {
  EXPECT_EQ(ErrorOf("a,b\n1,2,3\n"), "f.csv:2:5: expected 2 fields, found 3");
  EXPECT_EQ(ErrorOf("a,b\n1\n"), "f.csv:2:2: expected 2 fields, found 1");
  EXPECT_EQ(ErrorOf(""), "f.csv:1:1: empty file: no header line");
  EXPECT_EQ(ErrorOf("# only a comment\n\n"), "f.csv:1:1: empty file: no header line");
}

TEST(CsvTable, RepeatedOrEmptyColumnNamesMatterOnlyWhenAskedFor) {
  // A spreadsheet's stray columns: empty names, a repeated unknown name.
  const CsvTable t = CsvTable::Parse("f.csv", "a,b,a,,\n1,2,3,,\n");
  EXPECT_EQ(t.Find("b"), 1);
  EXPECT_EQ(t.Find("z"), -1);
  try {
    t.Require("a");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "f.csv:1:5: duplicate column 'a'");
  }
}

TEST(CsvTable, RequireNamesTheMissingColumn) {
  const CsvTable t = CsvTable::Parse("f.csv", "# c\na,b\n1,2\n");
  EXPECT_EQ(t.Require("b"), 1);
  EXPECT_EQ(t.Find("z"), -1);
  try {
    t.Require("z");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "f.csv:2:1: missing required column 'z'");
  }
}

TEST(CsvTable, MissingFileIsAnInputError) {
  try {
    CsvTable::Read("/nonexistent/dir/x.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.csv"), std::string::npos);
  }
}

TEST(FormatDouble, ShortestRoundTrip) {
  EXPECT_EQ(FormatDouble(0.1), "0.1");
  EXPECT_EQ(FormatDouble(200.0), "200");
  EXPECT_EQ(FormatDouble(-0.0), "0");
  const double x = 1.0 / 3.0;
  EXPECT_EQ(std::stod(FormatDouble(x)), x);
}

TEST(CsvWriter, WritesCommentsHeaderRowsAndChecksFieldCounts) {
  CsvWriter w({"a", "b"});
  w.Comment("softik test");
  w.Add(1.5).Add(std::string_view("ok"));
  w.EndRow();
  EXPECT_EQ(w.str(), "# softik test\na,b\n1.5,ok\n");
  w.Add(1.0);
  EXPECT_THROW(w.EndRow(), Error);
}

// Found by fuzzing (tests/fuzz/fuzz_tracker): a comment holding a line break,
// e.g. a Tracker track name with a lone CR, made a file that did not read back.
TEST(CsvWriter, ACommentWithLineBreaksStaysOneCommentLine) {
  CsvWriter w({"a"});
  w.Comment("track 'tip\rx,y\nz'");
  w.Add(1.0);
  w.EndRow();
  EXPECT_EQ(w.str(), "# track 'tip x,y z'\na\n1\n");
  const CsvTable t = CsvTable::Parse("f.csv", w.str());
  EXPECT_EQ(t.comments(), std::vector<std::string>{"track 'tip x,y z'"});
  ASSERT_EQ(t.rows().size(), 1u);
}

}  // namespace
}  // namespace softik

namespace softik {
namespace {

// Rows as CsvReader streams them from a file, and as CsvTable parses the
// same text: lines that span the reader's 64 KiB blocks, a CRLF split
// between two blocks, a BOM, comments anywhere.
TEST(CsvReader, StreamsAFileAsCsvTableParsesIt) {
  testing::ScratchDir dir;
  std::string text = "\xEF\xBB\xBF# head\r\na,b\r\n";
  for (int i = 0; text.size() < 300000; ++i) {
    text += std::to_string(i) + "," + std::string(static_cast<std::size_t>(i % 97), ' ') + "x" +
            std::to_string(i) + (i % 3 == 0 ? "\r\n" : i % 3 == 1 ? "\n" : "\r");
    if (i % 1000 == 0) text += "# comment " + std::to_string(i) + "\n";
    // Put a CRLF exactly across the first block boundary.
    if (text.size() < 65536 && text.size() + 200 > 65536) text += std::string(65535 - text.size(), ' ') + "\r\n";
  }
  testing::WriteText(dir / "big.csv", text);
  const CsvTable table = CsvTable::Parse(dir / "big.csv", text);
  CsvReader reader(dir / "big.csv");
  EXPECT_EQ(reader.header(), table.header());
  CsvReader::Row row;
  std::size_t n = 0;
  while (reader.Next(&row)) {
    ASSERT_LT(n, table.rows().size());
    EXPECT_EQ(row.line, table.rows()[n].line);
    EXPECT_EQ(row.fields, table.rows()[n].fields);
    EXPECT_EQ(row.cols, table.rows()[n].cols);
    ++n;
  }
  EXPECT_EQ(n, table.rows().size());
  EXPECT_EQ(reader.rows_read(), n);
  EXPECT_EQ(reader.comments(), table.comments());
}

TEST(CsvReader, StopsAtTheFirstBadLine) {
  testing::ScratchDir dir;
  testing::WriteText(dir / "f.csv", "a,b\n1,2\n3\n4,5\n");
  CsvReader reader(dir / "f.csv");
  CsvReader::Row row;
  ASSERT_TRUE(reader.Next(&row));
  try {
    reader.Next(&row);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("f.csv:3:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace softik
