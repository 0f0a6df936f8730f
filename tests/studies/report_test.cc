#include "studies/report.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "core/error.h"
#include "core/file_util.h"
#include "test_util.h"

namespace softik {
namespace {

// A fixed report with one of everything the reporters render.
StudyReport SampleReport() {
  StudyReport r;
  r.title = "softik study: <sample> & \"quotes\"";
  ReportSection s1;
  s1.title = "Results";
  s1.Paragraph("Table 1 below; run `softik study paper` to regenerate it. A | pipe & <tag>.");
  ReportTable t;
  t.header = {"model", "mean (mm)", "paper"};
  t.rows = {{"bp", "5.17", "5.17"}, {"analytical", "6.34", "n/a"}};
  s1.Table(t);
  s1.Figure("fig11");
  ReportSection s2;
  s2.title = "Provenance";
  s2.List({"softik `0.1.0`", "seed 7"});
  s2.Code("softik study paper --out out/paper\n");
  r.sections = {s1, s2};
  r.figures.push_back({"fig11", "figures/fig11.svg", "Fig. 11: error per waypoint",
                       "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"20\" height=\"10\">"
                       "<rect width=\"20\" height=\"10\" fill=\"#36c\"/></svg>\n"});
  Table1Row row;
  row.model = "bp";
  row.position = {41, 5.17, 9.35, 2.0, 2.46};
  row.pressure.mape_pct = 4.5;
  row.pressure.max_ape_pct = 5.9;
  row.pressure.r2 = 0.9767;
  r.table1 = {row};
  r.metrics = {{"seed", 7}, {"table1", {{{"model", "bp"}, {"mean_mm", 5.17}}}}};
  return r;
}

std::string GoldenPath(const std::string& name) { return std::string(SOFTIK_GOLDEN_DIR) + "/" + name; }

// Compares with the golden file; SOFTIK_UPDATE_GOLDEN=1 rewrites it instead.
void ExpectGolden(const std::string& name, const std::string& text) {
  const std::string path = GoldenPath(name);
  if (const char* u = std::getenv("SOFTIK_UPDATE_GOLDEN"); u != nullptr && std::string(u) == "1") {
    WriteFileAtomic(path, text);
    return;
  }
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " missing; run with SOFTIK_UPDATE_GOLDEN=1";
  EXPECT_EQ(text, softik::testing::ReadText(path)) << "golden " << name << " differs";
}

TEST(Reporters, GoldenOutputs) {
  const StudyReport r = SampleReport();
  for (const std::string& format : ReporterFormats()) {
    const auto reporter = MakeReporter(format);
    SCOPED_TRACE(format);
    ExpectGolden("sample." + reporter->file_name(), reporter->Render(r));
  }
}

TEST(Reporters, FileNames) {
  EXPECT_EQ(ReporterFormats(), (std::vector<std::string>{"markdown", "html", "csv", "json"}));
  EXPECT_EQ(MakeReporter("markdown")->file_name(), "report.md");
  EXPECT_EQ(MakeReporter("html")->file_name(), "report.html");
  EXPECT_EQ(MakeReporter("csv")->file_name(), "table1.csv");
  EXPECT_EQ(MakeReporter("json")->file_name(), "metrics.json");
  EXPECT_THROW(MakeReporter("pdf"), Error);
}

TEST(Reporters, HtmlEmbedsEveryFigureAndEscapesText) {
  const std::string html = MakeReporter("html")->Render(SampleReport());
  EXPECT_NE(html.find("src=\"data:image/svg+xml;base64," + Base64(SampleReport().figures[0].svg)),
            std::string::npos);
  EXPECT_EQ(html.find("figures/fig11.svg"), std::string::npos);  // self-contained
  EXPECT_NE(html.find("&lt;sample&gt; &amp; &quot;quotes&quot;"), std::string::npos);
  EXPECT_NE(html.find("<code>softik study paper</code>"), std::string::npos);
  const std::string md = MakeReporter("markdown")->Render(SampleReport());
  EXPECT_NE(md.find("![Fig. 11: error per waypoint](figures/fig11.svg)"), std::string::npos);
}

// Markdown's **bold** reads as bold in the HTML report too; inside code, or
// unpaired, the stars stay literal.
TEST(Reporters, HtmlRendersBoldOutsideCode) {
  StudyReport r;
  r.title = "t";
  ReportSection s;
  s.title = "s";
  s.Paragraph("**Offline estimates.** Then `a**b` and a lone ** star <x>.");
  r.sections.push_back(s);
  const std::string html = MakeReporter("html")->Render(r);
  EXPECT_NE(html.find("<p><strong>Offline estimates.</strong> Then <code>a**b</code> and a lone ** star &lt;x&gt;.</p>"),
            std::string::npos)
      << html;
  EXPECT_NE(MakeReporter("markdown")->Render(r).find("**Offline estimates.**"), std::string::npos);
}

TEST(Reporters, MissingFigureOrRaggedTableIsAnError) {
  StudyReport r = SampleReport();
  r.sections[0].Figure("fig99");
  EXPECT_THROW(MakeReporter("markdown")->Render(r), Error);
  EXPECT_THROW(MakeReporter("html")->Render(r), Error);
  r = SampleReport();
  r.sections[0].blocks[1].table.rows[0].pop_back();
  EXPECT_THROW(MakeReporter("markdown")->Render(r), Error);
  EXPECT_THROW(MakeReporter("html")->Render(r), Error);
}

TEST(Reporters, Base64KnownVectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64(std::string("\xff\x00\x80", 3)), "/wCA");
}

TEST(Reporters, Fixed) {
  EXPECT_EQ(Fixed(5.1749, 2), "5.17");
  EXPECT_EQ(Fixed(-0.0001, 2), "0.00");
  EXPECT_EQ(Fixed(std::nan(""), 2), "n/a");
  EXPECT_EQ(HtmlEscape("a<'b'>&"), "a&lt;&#39;b&#39;&gt;&amp;");
}

}  // namespace
}  // namespace softik
