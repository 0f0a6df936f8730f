// DATA.md's reading rules and CLI.md's error conventions on files the authors
// have never seen: foreign formatting is read as if clean; malformed files,
// malformed model files and bad options exit 2 with one line naming
// file:line:col; failures leave no output and no temporary behind.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <random>

#include "acceptance_util.h"

namespace softik::acceptance {
namespace {

// The same data as `clean`, the way other tools export it: BOM, CRLF,
// comments (also between rows), spaces and tabs around fields, columns in
// another order, unknown columns (text too), blank trailing lines, and
// R's write.csv quoting (quoted names, a quoted text field holding a comma),
// a spreadsheet's stray columns (an empty name, a repeated unknown name).
std::string Foreign(const std::string& clean) {
  const Csv c = ParseCsv(clean);
  std::vector<int> order(c.header.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(order.size() - 1 - i);
  std::string s = "\xEF\xBB\xBF# exported by another tool\r\n  # indented comment\r\n";
  auto row = [&](const std::vector<std::string>& fields, const std::string& extra) {
    std::string line = extra;
    for (int i : order) line += " ,\t" + fields[i] + " ";
    return line + "\r\n";
  };
  std::vector<std::string> quoted;
  for (const auto& h : c.header) quoted.push_back("\"" + h + "\"");
  s += row(quoted, "\"operator\",note,note,");
  for (std::size_t i = 0; i < c.rows.size(); ++i) {
    s += row(c.rows[i], std::string(i % 2 ? "alice" : "\"bob, \"\"the builder\"\"\"") + ",x,y,");
    if (i == 3) s += "# a comment between rows\r\n";
  }
  return s + "\r\n  \r\n\r\n";
}

TEST(AcceptanceInput, ForeignFormattingReadsLikeTheCleanFile) {
  ScratchDir dir;
  const std::string clean = GridCsv({0, 100, 200}, 1);
  WriteText(dir / "clean.csv", clean);
  WriteText(dir / "foreign.csv", Foreign(clean));
  for (const char* f : {"clean", "foreign"}) {
    const auto r = RunSoftik(std::string("train --data ") + f + ".csv --out " + f +
                                 ".json --epochs 15 --hidden 4 --seed 2",
                             dir.path());
    EXPECT_RUN_OK(r);
  }
  const auto a = ParseJson(ReadText(dir / "clean.json")), b = ParseJson(ReadText(dir / "foreign.json"));
  EXPECT_EQ(a["model"], b["model"]) << "the foreign file trained a different network";
  EXPECT_EQ(a["limits"], b["limits"]);

  const std::string targets = FarTargetsCsv();
  WriteText(dir / "t.csv", targets);
  WriteText(dir / "tf.csv", Foreign(targets));
  for (const char* f : {"t", "tf"}) {
    const auto r = RunSoftik(std::string("predict --model clean.json --targets ") + f + ".csv --out p" +
                                 f + ".csv",
                             dir.path());
    EXPECT_RUN_OK(r);
  }
  const Csv p = ReadCsv(dir / "pt.csv"), q = ReadCsv(dir / "ptf.csv");
  ASSERT_EQ(p.rows.size(), 8u);
  ASSERT_EQ(q.rows.size(), 8u);
  for (std::size_t i = 0; i < p.rows.size(); ++i) {
    for (const char* c : {"x_mm", "y_mm", "z_mm", "p1_kpa", "p2_kpa", "p3_kpa", "status"}) {
      EXPECT_EQ(p.Text(i, c), q.Text(i, c)) << i << " " << c;
    }
  }
}

struct BadFile {
  std::string name;
  std::string text;
  std::string where;  // what the one error line must name
};

// Samples files a reader rejects (DATA.md), and where it must say.
std::vector<BadFile> BadSamples() {
  const std::string h = "# provenance\np1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n";
  const std::string ok = "0,0,0,0,0,200\n100,0,0,0,-20,205\n";
  std::string garbage;
  std::mt19937 rng(5);
  for (int i = 0; i < 3000; ++i) garbage += static_cast<char>(rng() & 0xFF);
  return {
      {"missing_column", "# provenance\np1_kpa,p2_kpa,p3_kpa,x_mm,y_mm\n0,0,0,0,0\n", "b.csv:2:1"},
      {"nan", h + ok + "200,0,0,nan,0,200\n", "b.csv:5:9"},
      {"overflow", h + ok + "200,0,0,0,0,1e999\n", "b.csv:5:13"},
      {"not_a_number", h + "0,0,abc,0,0,200\n" + ok, "b.csv:3:5"},
      {"too_many_fields", h + ok + "200,0,0,0,0,200,7\n", "b.csv:5:"},
      {"duplicate_column", "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm,x_mm\n0,0,0,0,0,200,1\n", "b.csv:1:"},
      {"empty_file", "", "b.csv"},
      {"header_only", h + "\n\n", "b.csv"},
      {"binary_garbage", garbage, "b.csv"},
      {"nul_byte", h + std::string("0,0,0,0,0,2\0" "00\n", 15), "b.csv:3:"},
  };
}

TEST(AcceptanceInput, MalformedSamplesExitTwoNamingFileLineColumn) {
  ScratchDir dir;
  for (const BadFile& b : BadSamples()) {
    WriteText(dir / "b.csv", b.text);
    const auto before = Listing(dir.path());
    const auto r = RunSoftik("train --data b.csv --out m.json --epochs 5", dir.path());
    ExpectError(r, 2, b.where, b.name);
    EXPECT_EQ(Listing(dir.path()), before) << b.name << ": a failed run left files behind";
  }
}

TEST(AcceptanceInput, UnreadableInputsExitTwoNamingThePath) {
  ScratchDir dir;
  WriteText(dir / "s.csv", GridCsv({0, 200}, 1));
  std::filesystem::create_directory(dir.path() / "adir");
  const auto before = Listing(dir.path());
  ExpectError(RunSoftik("train --data adir --out m.json", dir.path()), 2, "adir", "directory");
  ExpectError(RunSoftik("train --data nothere.csv --out m.json", dir.path()), 2, "nothere.csv", "missing");
  ExpectError(RunSoftik("train --data s.csv/x.csv --out m.json", dir.path()), 2, "s.csv/x.csv",
              "path through a file");
  if (::geteuid() != 0) {
    WriteText(dir / "secret.csv", GridCsv({0, 200}, 1));
    ::chmod((dir / "secret.csv").c_str(), 0);
    ExpectError(RunSoftik("train --data secret.csv --out m.json", dir.path()), 2, "secret.csv",
                "unreadable");
    std::filesystem::remove(dir / "secret.csv");
  }
  EXPECT_EQ(Listing(dir.path()), before);
}

// Targets (predict) and elongation runs (calibrate) follow the same rules.
TEST(AcceptanceInput, MalformedTargetsAndElongationRunsExitTwo) {
  ScratchDir dir;
  WriteText(dir / "e.csv", ElongationCsv({0, 50, 100, 150, 200}, 1));
  auto r = RunSoftik("calibrate --data e.csv --out an.json", dir.path());
  EXPECT_RUN_OK(r);
  WriteText(dir / "p.csv", "previous output\n");
  const std::vector<BadFile> targets = {
      {"missing_z", "x_mm,y_mm\n0,0\n", "t.csv:1:1"},
      {"neg_inf", "x_mm,y_mm,z_mm\n0,0,200\n\n0,-inf,200\n", "t.csv:4:3"},
      {"wrong_count", "x_mm , y_mm , z_mm\r\n0,0\r\n", "t.csv:2:"},
  };
  for (const BadFile& b : targets) {
    WriteText(dir / "t.csv", b.text);
    r = RunSoftik("predict --model an.json --targets t.csv --out p.csv", dir.path());
    ExpectError(r, 2, b.where, b.name);
    EXPECT_EQ(ReadText(dir / "p.csv"), "previous output\n") << b.name << ": output touched";
  }
  WriteText(dir / "bad_e.csv", "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n0,0,0,0,0,200\n100,90,100,0,0,210\n");
  r = RunSoftik("calibrate --data bad_e.csv --out an.json", dir.path());
  ExpectError(r, 2, "bad_e.csv:3:", "unequal pressures in an elongation run");
}

// Model files that are not what predict, evaluate and drive need.
TEST(AcceptanceInput, MalformedModelFilesExitTwoNamingTheFile) {
  ScratchDir dir;
  WriteText(dir / "s.csv", GridCsv({0, 100, 200}, 1));
  WriteText(dir / "t.csv", "x_mm,y_mm,z_mm\n0,0,210\n");
  auto r = RunSoftik("train --data s.csv --out bp.json --epochs 5 --hidden 3", dir.path());
  EXPECT_RUN_OK(r);
  const std::string good = ReadText(dir / "bp.json");
  const nlohmann::json j = ParseJson(good);
  auto edit = [&](auto f) {
    nlohmann::json m = j;
    f(m);
    return m.dump(1);
  };
  std::string big_weight = edit([](nlohmann::json&) {});
  const auto at = big_weight.find("\"w\": [");
  ASSERT_NE(at, std::string::npos);
  const auto num = big_weight.find_first_of("-0123456789", at + 6);
  big_weight.replace(num, big_weight.find_first_of(",]", num) - num, "1e999");
  struct Case {
    std::string name, text, command, where;
  };
  const std::vector<Case> cases = {
      {"truncated", good.substr(0, good.size() / 2), "predict", "m.json:"},
      {"not_json", "\x7f" "ELF garbage\n", "drive", "m.json:1:1"},
      {"wrong_kind", edit([](nlohmann::json& m) { m["kind"] = "analytical"; }), "evaluate", "m.json"},
      {"unknown_kind", edit([](nlohmann::json& m) { m["kind"] = "lstm"; }), "drive", "m.json"},
      {"wrong_sizes", edit([](nlohmann::json& m) { m["model"]["network"]["hidden"] = 7; }), "predict", "m.json"},
      {"null_weight", edit([](nlohmann::json& m) { m["model"]["network"]["b"][0] = nullptr; }), "evaluate",
       "m.json"},
      {"nan_weight", good.substr(0, good.find("\"b\": [") + 6) + "NaN, " +
                         good.substr(good.find("\"b\": [") + 6), "drive", "m.json:"},
      {"overflowing_weight", big_weight, "predict", "m.json:"},
      {"inverted_limits", edit([](nlohmann::json& m) { m["limits"]["min_kpa"] = 300; }), "drive", "m.json"},
      {"format_version_0", edit([](nlohmann::json& m) { m["format_version"] = 0; }), "predict", "m.json"},
  };
  for (const Case& c : cases) {
    WriteText(dir / "m.json", c.text);
    const auto before = Listing(dir.path());
    std::string args = c.command + " --model m.json ";
    if (c.command == "predict") args += "--targets t.csv --out p.csv";
    if (c.command == "evaluate") args += "--data s.csv";
    if (c.command == "drive") args += "--targets t.csv --out run.csv";
    ExpectError(RunSoftik(args, dir.path()), 2, c.where, c.name + " (" + c.command + ")");
    EXPECT_EQ(Listing(dir.path()), before) << c.name;
  }
}

TEST(AcceptanceInput, BadUsageAndOutOfRangeValuesExitTwo) {
  ScratchDir dir;
  WriteText(dir / "s.csv", GridCsv({0, 200}, 1));
  const auto before = Listing(dir.path());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"train --data s.csv --out m.json --no-such-option", "--no-such-option"},
      {"sweep sideways --data s.csv --out d", "unknown subcommand 'sideways'"},
      {"predict --model m.json --targets s.csv", "--out"},
      {"train --data s.csv --out m.json --limits 200:0", "--limits"},
      {"train --data s.csv --out m.json --hidden 0", "hidden"},
      {"train --data s.csv --out m.json --threads -1", "--threads"},
      {"train --data s.csv --out m.json --seed -1", "--seed"},
      {"evaluate --model m.json --data s.csv --split middle", "--split"},
      {"trajectory figure8 --out f.csv --waypoints 1", "waypoints"},
      {"collect elongation --out e.csv --step 1e-9", "--step"},
  };
  for (const auto& [args, needle] : cases) ExpectError(RunSoftik(args, dir.path()), 2, needle, args);
  EXPECT_EQ(Listing(dir.path()), before);
}

// An output that cannot be written is a failure (exit 1) that leaves nothing
// behind: not the file, not a temporary; an existing output stays as it was.
TEST(AcceptanceInput, UnwritableOutputsFailWholeOrNotAtAll) {
  ScratchDir dir;
  WriteText(dir / "e.csv", ElongationCsv({0, 50, 100, 150, 200}, 1));
  WriteText(dir / "t.csv", "x_mm,y_mm,z_mm\n0,0,210\n");
  auto r = RunSoftik("calibrate --data e.csv --out an.json", dir.path());
  EXPECT_RUN_OK(r);
  std::filesystem::create_directory(dir.path() / "out_dir");
  WriteText(dir / "out_dir/keep.txt", "x");
  const auto before = Listing(dir.path());
  ExpectError(RunSoftik("predict --model an.json --targets t.csv --out no/such/dir/p.csv", dir.path()), 2,
              "no/such/dir/p.csv", "missing directory");
  ExpectError(RunSoftik("predict --model an.json --targets t.csv --out out_dir", dir.path()), 1, "out_dir",
              "output is a directory");
  EXPECT_EQ(Listing(dir.path()), before);

  // An output through a symbolic link replaces the file it points to, and
  // the link stays; a FIFO (like /dev/null or /dev/stdout) is written into,
  // not replaced by a plain file.
  std::filesystem::create_directory(dir.path() / "real");
  WriteText(dir / "real/p.csv", "old\n");
  std::filesystem::create_symlink("real/p.csv", dir.path() / "link.csv");
  EXPECT_RUN_OK(RunSoftik("predict --model an.json --targets t.csv --out link.csv", dir.path()));
  EXPECT_TRUE(std::filesystem::is_symlink(dir.path() / "link.csv"));
  EXPECT_EQ(ReadCsv(dir / "real/p.csv").rows.size(), 1u);
  ASSERT_EQ(::mkfifo((dir / "pipe").c_str(), 0600), 0);
  const int fd = ::open((dir / "pipe").c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(fd, 0);
  EXPECT_RUN_OK(RunSoftik("predict --model an.json --targets t.csv --out pipe", dir.path()));
  char buf[4096];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  ::close(fd);
  struct stat st {};
  ASSERT_EQ(::stat((dir / "pipe").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the FIFO was replaced by a plain file";
  ASSERT_GT(n, 0);
  const std::string got(buf, static_cast<std::size_t>(n));
  EXPECT_EQ(ParseCsv(got).rows.size(), 1u) << got;
  std::filesystem::remove(dir.path() / "pipe");

  // A sweep whose data is bad creates no output directory.
  WriteText(dir / "bad.csv", "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n0,0,0,0,0,nan\n");
  ExpectError(RunSoftik("sweep hidden --data bad.csv --out sw --from 3 --to 3 --repeats 1", dir.path()), 2,
              "bad.csv:2:");
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "sw"));
}

}  // namespace
}  // namespace softik::acceptance
