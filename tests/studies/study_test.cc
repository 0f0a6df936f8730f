// The study end to end through the softik executable, as a user runs it: a
// small `softik study paper`, byte-identical for --threads 1 and 2; Table 1
// recomputed from the run files; the HTML report in headless Chromium;
// `drive --model best`; nothing half-written on failure.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/csv.h"
#include "core/dataset.h"
#include "core/file_util.h"
#include "studies/study_paper.h"
#include "studies/table1.h"
#include "test_util.h"

namespace softik {
namespace {

namespace fs = std::filesystem;
using softik::testing::ReadText;
using softik::testing::RunSoftik;
using softik::testing::ScratchDir;

const std::string kSmall = softik::testing::kSmallStudy + " --seed 5";

// Every regular file under `dir`, relative path -> contents.
std::map<std::string, std::string> Tree(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = ReadText(e.path().string());
  }
  return out;
}

// Small studies shared by the tests of this file, each run at most once per
// process (ctest runs every test in a process of its own, perhaps in
// parallel, hence a directory per process).
class StudyTest : public ::testing::Test {
 protected:
  static const fs::path& Root() {
    static const fs::path root = [] {
      const fs::path r = fs::path(SOFTIK_BINARY_DIR) / "test_scratch" /
                         ("StudyTest-" + std::to_string(::getpid()));
      fs::remove_all(r);
      fs::create_directories(r);
      return r;
    }();
    return root;
  }
  static const softik::testing::RunResult& Study(const std::string& name, int threads) {
    static std::map<std::string, softik::testing::RunResult> runs;
    auto it = runs.find(name);
    if (it == runs.end()) {
      it = runs.emplace(name, RunSoftik("study paper --out " + name + " --threads " + std::to_string(threads) +
                                            " " + kSmall,
                                        Root()))
               .first;
    }
    return it->second;
  }
  static void TearDownTestSuite() {
    if (!::testing::Test::HasFailure()) fs::remove_all(Root());
  }
  void SetUp() override { one_ = Study("one", 1); }
  softik::testing::RunResult one_;
};

// Table 1's models: the paper's, then softik's.
std::vector<std::string> AllTable1Models() {
  std::vector<std::string> all = Table1Models();
  all.insert(all.end(), SoftikTable1Models().begin(), SoftikTable1Models().end());
  return all;
}

TEST_F(StudyTest, WritesTheWholeReport) {
  ASSERT_EQ(one_.status, 0) << one_.err;
  EXPECT_EQ(one_.err, "") << "stderr must stay quiet when it is not a terminal";
  EXPECT_NE(one_.out.find("report: one/report.html"), std::string::npos) << one_.out;
  const fs::path d = Root() / "one";
  for (const char* f : {"report.md", "report.html", "table1.csv", "metrics.json", "best.json", "timing.json",
                        "data/samples.csv", "data/elongation.csv", "data/figure8.csv", "sweeps/hidden.json",
                        "sweeps/lr.json", "sweeps/lr-losses.csv", "figures/fig5.svg", "figures/fig6a.svg",
                        "figures/fig6b.svg", "figures/fig7.svg", "figures/fig9.svg", "figures/fig11.svg"}) {
    EXPECT_TRUE(fs::exists(d / f)) << f;
  }
  for (const std::string& m : AllTable1Models()) {
    EXPECT_TRUE(fs::exists(d / ("runs/" + m + ".csv"))) << m;
    EXPECT_TRUE(fs::exists(d / ("eval/" + m + ".csv"))) << m;
    EXPECT_TRUE(fs::exists(d / ("models/" + m + ".json"))) << m;
    EXPECT_TRUE(fs::exists(d / ("figures/fig10-" + m + ".svg"))) << m;
    EXPECT_EQ(ReadRun((d / ("runs/" + m + ".csv")).string()).size(), 11u);
  }
  for (const auto& e : fs::directory_iterator(d)) {
    EXPECT_EQ(e.path().filename().string().rfind(".partial", 0), std::string::npos) << e.path();
  }
  // Table 1: a row per model, in order, with finite numbers.
  const CsvTable t = CsvTable::Parse("table1.csv", ReadText((d / "table1.csv").string()));
  // DATA.md's columns, then (on the simulated rig) the noise-free tip's error.
  EXPECT_EQ(t.header(), (std::vector<std::string>{"model", "mean_mm", "max_mm", "std_mm", "mean_pct_length",
                                                  "mape_pct", "max_ape_pct", "r2", "true_mean_mm",
                                                  "true_max_mm", "true_std_mm"}));
  // The paper's rows (the reproduction), then softik's.
  const std::vector<std::string> all = AllTable1Models();
  ASSERT_EQ(t.rows().size(), all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(t.rows()[i].fields[0], all[i]);
    for (int c = 1; c < 8; ++c) EXPECT_NO_THROW(t.Number(t.rows()[i], c));
    EXPECT_LT(t.Number(t.rows()[i], 4), 25.0);  // every model drives near the path (% of length)
  }
  const auto metrics = nlohmann::json::parse(ReadText((d / "metrics.json").string()));
  EXPECT_TRUE(metrics.contains("bp_ahead_of_analytical"));
  EXPECT_EQ(metrics["inputs"].size(), 2u);
  EXPECT_EQ(metrics["inputs"][0]["sha256"], Sha256OfFile((d / "data/samples.csv").string()));
  // The report quotes the paper's values, labelled as the paper's.
  const std::string md = ReadText((d / "report.md").string());
  EXPECT_NE(md.find("The paper's values"), std::string::npos);
  EXPECT_NE(md.find("5.17"), std::string::npos);
  EXPECT_NE(md.find("12.96"), std::string::npos);
  EXPECT_NE(md.find("0.9767"), std::string::npos);
  EXPECT_NE(md.find("Provenance"), std::string::npos);
  EXPECT_NE(md.find(Sha256OfFile((d / "data/samples.csv").string())), std::string::npos);
  EXPECT_NE(md.find("Ceres Solver"), std::string::npos);
  EXPECT_NE(md.find("OpenCV"), std::string::npos);
  EXPECT_EQ(md.find("seconds"), std::string::npos);
}

TEST_F(StudyTest, ByteIdenticalForOneAndTwoThreads) {
  ASSERT_EQ(one_.status, 0) << one_.err;
  const auto& two = Study("two", 2);
  ASSERT_EQ(two.status, 0) << two.err;
  auto a = Tree(Root() / "one"), b = Tree(Root() / "two");
  ASSERT_TRUE(a.count("timing.json"));
  a.erase("timing.json");  // wall times: outside the promise
  b.erase("timing.json");
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, text] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(text == b[name]) << name << " differs between --threads 1 and --threads 2";
  }
}

TEST_F(StudyTest, Table1IsRecomputedFromTheRunFiles) {
  ASSERT_EQ(one_.status, 0) << one_.err;
  const fs::path d = Root() / "one";
  EXPECT_EQ(FormatTable1Csv(Table1FromFiles(d.string(), AllTable1Models())), ReadText((d / "table1.csv").string()));
  // And by hand from the run file's error column.
  const auto run = ReadRun((d / "runs/bp.csv").string());
  double sum = 0.0;
  for (const auto& r : run) {
    EXPECT_NEAR(r.error_mm, (r.measured_mm - r.target_mm).norm(), 1e-9);
    sum += r.error_mm;
  }
  const CsvTable t = CsvTable::Parse("table1.csv", ReadText((d / "table1.csv").string()));
  EXPECT_NEAR(t.Number(t.rows()[0], 1), sum / static_cast<double>(run.size()), 1e-12);
}

// Runs Debian's chromium headless on `html` with a probe that counts the
// images that loaded and the errors raised; returns "images=N loaded=M errors=E".
std::string OpenInChromium(const fs::path& html, const fs::path& scratch, std::string* console) {
  std::string text = ReadText(html.string());
  const std::string probe =
      "<script>\nwindow.__e = 0;\n"
      "window.addEventListener('error', function () { window.__e++; }, true);\n"
      "window.addEventListener('load', function () {\n"
      "  var imgs = document.images, ok = 0;\n"
      "  for (var i = 0; i < imgs.length; i++) if (imgs[i].complete && imgs[i].naturalWidth > 0) ok++;\n"
      "  var p = document.createElement('pre'); p.id = 'softik-probe';\n"
      "  p.textContent = 'images=' + imgs.length + ' loaded=' + ok + ' errors=' + window.__e;\n"
      "  document.body.appendChild(p);\n});\n</script>\n";
  const std::size_t head = text.find("<head>");
  if (head == std::string::npos) return "no <head>";
  text.insert(head + 6, "\n" + probe);
  const fs::path probed = scratch / "probed.html";
  softik::testing::WriteText(probed.string(), text);
  const fs::path out = scratch / "dom.txt", err = scratch / "chromium.txt";
  const std::string cmd =
      "chromium --headless --no-sandbox --disable-gpu --disable-background-networking "
      "--disable-component-update --disable-sync --no-first-run --user-data-dir='" +
      (scratch / "profile").string() + "' --enable-logging=stderr --v=0 --virtual-time-budget=10000 "
      "--dump-dom 'file://" + probed.string() + "' >'" + out.string() + "' 2>'" + err.string() + "'";
  if (std::system(cmd.c_str()) != 0) return "chromium failed: " + ReadText(err.string());
  *console = "";
  const std::string log = ReadText(err.string());
  std::size_t pos = 0;
  while ((pos = log.find(":CONSOLE", pos)) != std::string::npos) {
    const std::size_t end = log.find('\n', pos);
    *console += log.substr(pos, end - pos) + "\n";
    pos = end;
  }
  const std::string dom = ReadText(out.string());
  static const std::regex re("images=\\d+ loaded=\\d+ errors=\\d+");
  std::smatch m;
  std::regex_search(dom, m, re);
  return m.empty() ? "probe did not run" : m.str();
}

TEST_F(StudyTest, HtmlReportOpensInHeadlessChromium) {
  ASSERT_EQ(one_.status, 0) << one_.err;
  ASSERT_EQ(std::system("command -v chromium >/dev/null 2>&1"), 0)
      << "Debian's chromium is not installed: this test needs it (scripts/setup installs it)";
  const fs::path d = Root() / "one";
  std::size_t figures = 0;
  for (const auto& e : fs::directory_iterator(d / "figures")) figures += e.path().extension() == ".svg";
  // Figs. 5, 6a, 6b, 7, 9; a Fig. 10 per model of Table 1; Fig. 11; the
  // closed-loop figure (beyond the paper, studies/beyond.h).
  ASSERT_EQ(figures, 5u + AllTable1Models().size() + 1u + 1u);
  const std::string html = ReadText((d / "report.html").string());
  EXPECT_EQ(html.find("src=\"figures/"), std::string::npos) << "the HTML must embed its figures";
  ScratchDir scratch;
  std::string console;
  const std::string probe = OpenInChromium(d / "report.html", scratch.path(), &console);
  EXPECT_EQ(probe, "images=" + std::to_string(figures) + " loaded=" + std::to_string(figures) + " errors=0");
  EXPECT_EQ(console, "") << "console messages while loading the report";
}

TEST_F(StudyTest, DriveWithTheModelTheStudyChose) {
  ASSERT_EQ(one_.status, 0) << one_.err;
  ScratchDir dir;
  // Through the study directory...
  auto r = RunSoftik("drive --model '" + (Root() / "one").string() + "' --targets '" +
                         (Root() / "one/data/figure8.csv").string() + "' --out run.csv --seed 5",
                     dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadRun(dir / "run.csv").size(), 11u);
  // ... and through the pointer `study paper` leaves for --model best.
  setenv("SOFTIK_STATE_DIR", (dir.path() / "state").string().c_str(), 1);
  r = RunSoftik("drive --model best --targets t.csv --out run2.csv", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no study has chosen a model yet"), std::string::npos) << r.err;
  r = RunSoftik(std::string("study paper --out s --threads 2 ") +
                    std::regex_replace(kSmall, std::regex(" --no-pointer"), ""),
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadText(dir / "state/last-study"), fs::absolute(dir.path() / "s").lexically_normal().string() + "\n");
  r = RunSoftik("drive --model best --targets s/data/figure8.csv --out run2.csv --json", dir.path());
  unsetenv("SOFTIK_STATE_DIR");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto metrics = nlohmann::json::parse(ReadText(dir / "s/metrics.json"));
  const auto chosen = nlohmann::json::parse(ReadText(dir / "s/best.json"));
  EXPECT_EQ(j["kind"], chosen["kind"]) << metrics["best_model"];
  EXPECT_EQ(j["n"], 11);
  EXPECT_NE(ReadText(dir / "run2.csv").find("best.json"), std::string::npos);
}

TEST_F(StudyTest, BestModelHasTheLowestValidationDriveError) {
  ASSERT_EQ(one_.status, 0) << one_.err;
  const auto metrics = nlohmann::json::parse(ReadText((Root() / "one/metrics.json").string()));
  const auto& errors = metrics["best_model_validation_mean_mm"];
  // Every model of Table 1 is a candidate, softik's too.
  ASSERT_EQ(errors.size(), AllTable1Models().size()) << errors.dump();
  std::string lowest;
  double lowest_mm = 1e300;
  for (const std::string& name : AllTable1Models()) {
    ASSERT_TRUE(errors.contains(name)) << name;
    const double mm = errors[name].get<double>();
    EXPECT_GT(mm, 0.0) << name;
    EXPECT_LT(mm, 100.0) << name;
    if (mm < lowest_mm) lowest = name, lowest_mm = mm;
  }
  EXPECT_EQ(metrics["best_model"], lowest);
  // best.json is that model's file, byte for byte, and the report says which it is.
  EXPECT_EQ(ReadText((Root() / "one/best.json").string()),
            ReadText((Root() / ("one/models/" + lowest + ".json")).string()));
  EXPECT_NE(ReadText((Root() / "one/report.md").string()).find("The best model for the rig is " + lowest),
            std::string::npos);
}

TEST_F(StudyTest, RunsOnGivenDataWithoutCollecting) {
  ASSERT_EQ(one_.status, 0) << one_.err;
  ScratchDir dir;
  const std::string samples = (Root() / "one/data/samples.csv").string();
  const std::string elong = (Root() / "one/data/elongation.csv").string();
  // --rig sim: the files came from the simulated rig, which is to be driven
  // (without --rig the study would estimate offline).
  const auto r = RunSoftik(std::string("study paper --out real --threads 2 --rig sim ") + kSmall + " --data '" +
                               samples + "' --elongation '" + elong + "'",
                           dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  const std::string md = ReadText(dir / "real/report.md");
  EXPECT_NE(md.find("--data and --elongation"), std::string::npos);
  EXPECT_NE(md.find("shows the same simulated build and configuration"), std::string::npos);
  EXPECT_NE(md.find(Sha256OfFile(samples)), std::string::npos);
  EXPECT_NE(md.find(Sha256OfFile(elong)), std::string::npos);
  // Same data and seed: the same models as the study that collected it.
  EXPECT_EQ(ReadText(dir / "real/table1.csv"), ReadText((Root() / "one/table1.csv").string()));
}

// --input-decay trains the study's networks with the penalty, says so, and
// changes them; the default study records none.
TEST_F(StudyTest, InputDecayReachesTheNetworksAndTheReport) {
  ASSERT_EQ(one_.status, 0) << one_.err;
  EXPECT_FALSE(nlohmann::json::parse(ReadText(Root() / "one/metrics.json"))["options"]["training"].contains("input_decay"));
  ScratchDir dir;
  const std::string samples = (Root() / "one/data/samples.csv").string();
  const std::string elong = (Root() / "one/data/elongation.csv").string();
  const auto r = RunSoftik(std::string("study paper --out dec --input-decay 1e-5 ") + kSmall + " --data '" +
                               samples + "' --elongation '" + elong + "'",
                           dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(ReadText(dir / "dec/metrics.json"))["options"]["training"]["input_decay"], 1e-5);
  EXPECT_NE(ReadText(dir / "dec/report.md").find("input-weight decay"), std::string::npos);
  EXPECT_NE(ReadText(dir / "dec/table1.csv"), ReadText((Root() / "one/table1.csv").string()));
  EXPECT_EQ(RunSoftik(std::string("study paper --out bad --input-decay -1 ") + kSmall, dir.path()).status, 2);
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

TEST(Study, FailureLeavesNothingHalfWritten) {
  ScratchDir dir;
  // Fails before any work: no gnuplot.
  auto r = RunSoftik(std::string("study paper --out s --gnuplot softik-no-such-gnuplot ") + kSmall, dir.path());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("softik: error:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "s/report.md"));
  // Fails after the work directory exists: a malformed data file.
  softik::testing::WriteText(dir / "bad.csv", "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n0,0,0,1,2,oops\n");
  softik::testing::WriteText(dir / "elong.csv", "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n0,0,0,0,0,210\n");
  r = RunSoftik(std::string("study paper --out s ") + kSmall + " --data bad.csv --elongation elong.csv",
                dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad.csv:2:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "s")) << "a failed study must leave no files, not even its --out directory";
  r = RunSoftik("study paper --out s --data only-samples.csv", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--elongation"), std::string::npos) << r.err;
  r = RunSoftik("study paper --out s --repeats 0", dir.path());
  EXPECT_EQ(r.status, 2);
}

TEST(Study, FailureLeavesNoNewDirectoryAndAnOldOneAsItWas) {
  ScratchDir dir;
  softik::testing::WriteText(dir / "bad.csv", "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n0,0,0,1,2,oops\n");
  softik::testing::WriteText(dir / "elong.csv", "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n0,0,0,0,0,210\n");
  const std::string data = std::string(" ") + kSmall + " --data bad.csv --elongation elong.csv";
  // A nested --out whose parents do not exist either: none of them is left.
  auto r = RunSoftik("study paper --out new/deeper/s" + data, dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad.csv:2:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "new"));
  // An --out that existed before, holding a file, stays exactly as it was.
  fs::create_directories(dir.path() / "old/keep");
  softik::testing::WriteText(dir / "old/keep/note.txt", "mine\n");
  r = RunSoftik("study paper --out old" + data, dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(Tree(dir.path() / "old"), (std::map<std::string, std::string>{{"keep/note.txt", "mine\n"}}));
  std::vector<std::string> entries;
  for (const auto& e : fs::directory_iterator(dir.path() / "old")) entries.push_back(e.path().filename().string());
  EXPECT_EQ(entries, std::vector<std::string>{"keep"});
  // An existing empty --out stays, empty.
  fs::create_directories(dir.path() / "empty");
  r = RunSoftik("study paper --out empty" + data, dir.path());
  EXPECT_EQ(r.status, 2);
  ASSERT_TRUE(fs::is_directory(dir.path() / "empty"));
  EXPECT_TRUE(fs::is_empty(dir.path() / "empty"));
}

TEST(Study, TrajectoryAndSweepCommands) {
  ScratchDir dir;
  auto r = RunSoftik("trajectory figure8 --out f8.csv", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto targets = ReadTargets(dir / "f8.csv");
  EXPECT_EQ(targets.size(), 41u);
  r = RunSoftik("trajectory figure8 --out big.csv --half-width-x 500", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("waypoint"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "big.csv"));
  r = RunSoftik("collect grid --out grid.csv --repeats 1 --seed 3", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string sweep = "sweep hidden --data grid.csv --from 12 --to 13 --repeats 2 --epochs 60 --seed 3 ";
  r = RunSoftik(sweep + "--out h1 --threads 1", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunSoftik(sweep + "--out h2 --threads 2 --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["runs"].size(), 8u);
  for (const char* key : {"hidden", "lr", "trainer", "seed", "r2", "test_loss", "iterations"}) {
    EXPECT_TRUE(j["runs"][0].contains(key)) << key;
  }
  EXPECT_TRUE(j.contains("best"));
  for (const char* f : {"sweep.json", "runs.csv", "fig5.svg"}) {
    EXPECT_EQ(ReadText(dir / (std::string("h1/") + f)), ReadText(dir / (std::string("h2/") + f))) << f;
  }
  // sweep.json records how the networks were trained; --input-decay reaches them.
  const auto h1 = nlohmann::json::parse(ReadText(dir / "h1/sweep.json"));
  EXPECT_EQ(h1["training"]["max_iterations"], 60);
  EXPECT_FALSE(h1["training"].contains("input_decay"));
  r = RunSoftik(sweep + "--out h3 --input-decay 1e-4", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(ReadText(dir / "h3/sweep.json"))["training"]["input_decay"], 1e-4);
  EXPECT_NE(ReadText(dir / "h1/runs.csv"), ReadText(dir / "h3/runs.csv"));
  r = RunSoftik(sweep + "--out h4 --input-decay -1", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--input-decay"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "h4"));
  r = RunSoftik("sweep lr --data grid.csv --lrs 0.01,0.1 --hidden 8 --epochs 60 --out lr --seed 3", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"sweep.json", "runs.csv", "losses.csv", "fig6a.svg", "fig6b.svg"}) {
    EXPECT_TRUE(fs::exists(dir / (std::string("lr/") + f))) << f;
  }
  r = RunSoftik("sweep lr --data grid.csv --lrs 0.01,-1 --out lr2", dir.path());
  EXPECT_EQ(r.status, 2);
}

}  // namespace
}  // namespace softik
