// softik run as a hostile user and a faulty rig would (issue 17, host part):
// FIFOs as inputs, seeds beyond 64 bits, limits beyond any rig, overflowing
// data, an output that is an input, model files with wrong, repeated or
// non-physical content, an exec rig whose every reply has a bad checksum,
// outputs into missing directories, two resumed collections on one journal,
// torn journals, a collection killed with SIGKILL, and files too large to
// hold whole. Every case: exit 2 (or 1 for the rig), one line naming the
// culprit, no output left behind, never a hang.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "acceptance_util.h"

namespace softik::acceptance {
namespace {

namespace fs = std::filesystem;

// RunSoftik under `timeout`: a run that would hang (a FIFO nobody writes)
// ends with status 124 instead of hanging the suite.
RunResult RunBounded(const std::string& args, const fs::path& dir, int seconds = 60) {
  const char* exe = std::getenv("SOFTIK_EXE");
  RunResult r;
  if (exe == nullptr) {
    ADD_FAILURE() << "SOFTIK_EXE is not set; run the tests through ctest";
    return r;
  }
  const std::string out = (dir / ".stdout").string(), err = (dir / ".stderr").string();
  const std::string cmd = "cd '" + dir.string() + "' && timeout -k 5 " + std::to_string(seconds) +
                          " '" + exe + "' " + args + " >'" + out + "' 2>'" + err + "' </dev/null";
  const int rc = std::system(cmd.c_str());
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
  r.out = ReadText(out);
  r.err = ReadText(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

std::vector<double> Levels(double from, double to, double step) {
  std::vector<double> v;
  for (double p = from; p <= to + 1e-9; p += step) v.push_back(p);
  return v;
}

// Small valid inputs: grid samples, an elongation run, targets, and an
// analytical model made from them.
struct Inputs {
  explicit Inputs(const ScratchDir& dir) {
    WriteText(dir / "s.csv", GridCsv({0, 100, 200}, 2));
    WriteText(dir / "e.csv", ElongationCsv(Levels(0, 200, 20), 2));
    WriteText(dir / "t.csv", "x_mm,y_mm,z_mm\n0,0,210\n5,-5,212\n");
    const RunResult r = RunSoftik("calibrate --data e.csv --out an.json", dir.path());
    EXPECT_EQ(r.status, 0) << r.err;
  }
};

// ---- 7: a FIFO as an input ---------------------------------------------------

TEST(HostileInput, AFifoAsAnInputIsRefusedNotWaitedOn) {
  ScratchDir dir;
  Inputs in(dir);
  ASSERT_EQ(::mkfifo((dir / "pipe").c_str(), 0600), 0);
  const std::vector<std::string> runs = {
      "train --data pipe --out m.json --hidden 3 --epochs 5",
      "predict --model pipe --targets t.csv --out p.csv",
      "predict --model an.json --targets pipe --out p.csv",
      "evaluate --model pipe --data s.csv",
      "evaluate --model an.json --data pipe",
      "drive --model pipe --targets t.csv --out run.csv",
      "drive --model an.json --targets pipe --out run.csv",
      "calibrate --data pipe --out a2.json",
      "calibrate --data e.csv --out a2.json --grid pipe",
  };
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto before = Listing(dir.path());
    const RunResult r = RunBounded(runs[i], dir.path(), 30);
    ExpectError(r, 2, "pipe", runs[i]);
    EXPECT_NE(r.err.find("FIFO"), std::string::npos) << runs[i] << ": " << r.err;
    EXPECT_EQ(Listing(dir.path()), before) << runs[i];
  }
  // The same for a rig configuration and a directory given as a file.
  ExpectError(RunBounded("calibrate --data e.csv --out a2.json --rig-config pipe", dir.path(), 30), 2,
              "pipe", "--rig-config FIFO");
  fs::create_directory(dir.path() / "d");
  ExpectError(RunBounded("calibrate --data d --out a2.json", dir.path(), 30), 2, "d: is a directory",
              "directory as --data");
}

// ---- 8: seeds ------------------------------------------------------------------

TEST(HostileInput, SeedsBeyond64BitsNegativeOrNotNumbersAreInputErrors) {
  ScratchDir dir;
  for (const std::string seed :
       {"99999999999999999999999", "18446744073709551616", "-1", "abc", "1e3", "0x10", ""}) {
    const std::string args = "collect elongation --out e.csv --repeats 1 --step 100 --seed '" + seed + "'";
    const RunResult r = RunBounded(args, dir.path());
    ExpectError(r, 2, "--seed", args);
    EXPECT_FALSE(fs::exists(dir.path() / "e.csv")) << args;
  }
  // 2^64 - 1 is a seed, and it is the one recorded.
  EXPECT_RUN_OK(RunBounded(
      "collect elongation --out e.csv --repeats 1 --step 100 --seed 18446744073709551615", dir.path()));
  EXPECT_NE(ReadText(dir / "e.csv").find("seed=18446744073709551615"), std::string::npos);
}

// ---- 9: limits beyond any rig ------------------------------------------------------

TEST(HostileInput, LimitsBeyondThePhysicalRangeAreRefusedBeforeAnythingIsCommanded) {
  ScratchDir dir;
  Inputs in(dir);
  const auto before = Listing(dir.path());
  for (const std::string args : {
           "train --data s.csv --out m.json --hidden 3 --epochs 5 --limits=-1e9:1e9",
           "calibrate --data e.csv --out a2.json --limits=-1e9:1e9",
           "drive --model an.json --targets t.csv --out run.csv --limits=-1e9:1e9",
           "collect grid --out g.csv --limits=-1e9:1e9",
           "collect grid --out g.csv --limits=-1e9:1e9 --resume",
           "collect elongation --out g.csv --limits=-200:100",
       }) {
    const RunResult r = RunBounded(args, dir.path());
    ExpectError(r, 2, "--limits", args);
    EXPECT_NE(r.err.find("physical range"), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(Listing(dir.path()), before) << args;
  }
  // Within softik's bounds but beyond the simulated rig's valves (its
  // configuration: -50 to 300 kPa by default, wider with --rig-config).
  const RunResult r = RunBounded("collect grid --out g.csv --limits 0:400", dir.path());
  ExpectError(r, 2, "simulated rig's physical range -50:300", "sim range");
  WriteText(dir / "wide.json", R"({"pressure": {"max_kpa": 450}})");
  EXPECT_RUN_OK(RunBounded("collect grid --out g.csv --limits 0:400 --levels 0,400 --repeats 1 "
                           "--rig-config wide.json",
                           dir.path()));
  EXPECT_EQ(ReadCsv(dir / "g.csv").rows.size(), 8u);
}

// ---- 10: calibrate with an overflowing length ------------------------------------------

TEST(HostileInput, CalibrateWithALengthOf1e308NamesFileAndLine) {
  ScratchDir dir;
  std::string e = ElongationCsv(Levels(0, 200, 20), 2);
  // Line 6: the 5th data row.
  std::vector<std::string> lines;
  for (std::size_t pos = 0; pos < e.size();) {
    const std::size_t nl = e.find('\n', pos);
    lines.push_back(e.substr(pos, nl - pos));
    pos = nl + 1;
  }
  lines[5] = "40,40,40,0,0,1e308,0";
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  WriteText(dir / "big.csv", text);
  const RunResult r = RunBounded("calibrate --data big.csv --out an.json", dir.path());
  ExpectError(r, 2, "big.csv:6", "calibrate 1e308");
  EXPECT_FALSE(fs::exists(dir.path() / "an.json"));

  // The same data under study paper --elongation: the same file:line.
  WriteText(dir / "s.csv", GridCsv({0, 100, 200}, 2));
  const RunResult s = RunBounded("study paper --out st --data s.csv --elongation big.csv --seed 1 " +
                                     std::string(testing::kSmallStudy),
                                 dir.path(), 300);
  ExpectError(s, 2, "big.csv:6", "study paper --elongation 1e308");
  EXPECT_FALSE(fs::exists(dir.path() / "st"));
}

// ---- 11: an output that is an input ----------------------------------------------------

TEST(HostileInput, AnOutputThatIsAnInputIsRefusedAndTheInputKept) {
  ScratchDir dir;
  Inputs in(dir);
  const std::string data = ReadText(dir / "s.csv");
  ASSERT_EQ(::link((dir / "s.csv").c_str(), (dir / "hard.csv").c_str()), 0);
  fs::create_symlink("s.csv", dir.path() / "soft.csv");
  for (const std::string out : {"s.csv", "./s.csv", "hard.csv", "soft.csv"}) {
    const std::string args = "train --data s.csv --out " + out + " --hidden 3 --epochs 5";
    const RunResult r = RunBounded(args, dir.path());
    ExpectError(r, 2, "same file as --data", args);
    EXPECT_EQ(ReadText(dir / "s.csv"), data) << args;
  }
  const std::string targets = ReadText(dir / "t.csv");
  ExpectError(RunBounded("predict --model an.json --targets t.csv --out t.csv", dir.path()), 2,
              "same file as --targets", "predict");
  EXPECT_EQ(ReadText(dir / "t.csv"), targets);
  const std::string model = ReadText(dir / "an.json");
  ExpectError(RunBounded("drive --model an.json --targets t.csv --out an.json", dir.path()), 2,
              "same file as --model", "drive");
  ExpectError(RunBounded("calibrate --data e.csv --out e.csv", dir.path()), 2, "same file as --data",
              "calibrate");
  EXPECT_EQ(ReadText(dir / "an.json"), model);
}

// ---- 12: model files ------------------------------------------------------------------

// `text` with the first `from` replaced by `to` (the test fails if absent).
std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(HostileInput, ModelFilesNameTheJsonPointerAndRefuseRepeatsAndNonPhysicalValues) {
  ScratchDir dir;
  Inputs in(dir);
  const RunResult trained =
      RunSoftik("train --data s.csv --out bp.json --hidden 3 --epochs 5 --split all --json", dir.path());
  ASSERT_EQ(trained.status, 0) << trained.err;
  ASSERT_TRUE(fs::exists(dir.path() / "bp.json"));
  const nlohmann::json bp = nlohmann::json::parse(ReadText(dir / "bp.json"));
  const nlohmann::json an = nlohmann::json::parse(ReadText(dir / "an.json"));
  auto expect_refused = [&](const nlohmann::json& j, const std::string& needle, const std::string& what) {
    WriteText(dir / "bad.json", j.dump(1));
    const RunResult r = RunBounded("predict --model bad.json --targets t.csv --out p.csv", dir.path());
    ExpectError(r, 2, "bad.json", what);
    EXPECT_NE(r.err.find(needle), std::string::npos) << what << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir.path() / "p.csv")) << what;
  };
  nlohmann::json j = bp;
  j["model"]["network"]["b"] = "oops";
  expect_refused(j, "/model/network/b", "b a string");
  j = bp;
  j["model"]["network"]["b"][1] = 1e308;
  expect_refused(j, "/model/network/b/1", "weight 1e308");
  j = bp;
  j["model"]["network"]["v"][0][2] = -1e300;
  expect_refused(j, "/model/network/v/0/2", "weight -1e300");
  j = bp;
  j["model"]["network"].erase("w");
  expect_refused(j, "/model/network/w", "w missing");
  j = an;
  j["model"]["parameters"]["k_per_mpa"] = 1e300;
  expect_refused(j, "/model/parameters/k_per_mpa", "k 1e300");
  j = an;
  j["model"]["parameters"]["l0_mm"] = "210";
  expect_refused(j, "/model/parameters/l0_mm", "l0 a string");
  j = an;
  j["limits"]["max_kpa"] = 1e9;
  expect_refused(j, "/limits", "limits 0:1e9");

  // Repeated keys: nlohmann would keep the last one silently.
  const std::string text = ReadText(dir / "an.json");
  WriteText(dir / "bad.json", Replace(text, "\"k_per_mpa\":", "\"k_per_mpa\": 5, \"k_per_mpa\":"));
  RunResult r = RunBounded("predict --model bad.json --targets t.csv --out p.csv", dir.path());
  ExpectError(r, 2, "bad.json", "repeated k");
  EXPECT_NE(r.err.find("/model/parameters/k_per_mpa appears twice"), std::string::npos) << r.err;
  WriteText(dir / "bad.json", Replace(text, "{", "{\"kind\": \"bp\", "));
  r = RunBounded("evaluate --model bad.json --data s.csv --split all", dir.path());
  ExpectError(r, 2, "/kind appears twice", "repeated kind");
}

// ---- 13: import tracker -------------------------------------------------------------------

TEST(HostileInput, ImportTrackerRefusesSchedulePressuresOutsideTheLimits) {
  ScratchDir dir;
  WriteText(dir / "front.txt", "mass A\nt\tx\ty\n0.000\t0.000\t0.2100\n1.000\t0.0100\t0.2050\n2.000\t0.0\t0.21\n");
  WriteText(dir / "side.txt", "mass A\nt\tx\ty\n0.000\t0.000\t0.2100\n1.000\t0.0200\t0.2050\n2.000\t0.0\t0.21\n");
  const std::string import =
      "import tracker --view front.txt --view side.txt --axes=x,z --axes=-y,z --scale-mm 1000 "
      "--pressures sched.csv --out s.csv";
  WriteText(dir / "sched.csv", "p1_kpa,p2_kpa,p3_kpa,t_s\n0,0,0,0\n-80,0,0,1\n0,0,0,2\n");
  ExpectError(RunBounded(import, dir.path()), 2, "sched.csv:3:1", "-80 kPa");
  WriteText(dir / "sched.csv", "p1_kpa,p2_kpa,p3_kpa,t_s\n0,0,0,0\n0,0,0,1\n0,0,1e9,2\n");
  ExpectError(RunBounded(import, dir.path()), 2, "sched.csv:4:5", "1e9 kPa");
  EXPECT_FALSE(fs::exists(dir.path() / "s.csv"));
  // --limits widens them, within the physical range.
  WriteText(dir / "sched.csv", "p1_kpa,p2_kpa,p3_kpa,t_s\n0,0,0,0\n-80,0,0,1\n0,0,0,2\n");
  const RunResult wide = RunBounded(import + " --limits=-90:200", dir.path());
  EXPECT_EQ(wide.status, 0) << wide.err;
  EXPECT_EQ(ReadCsv(dir / "s.csv").rows.size(), 3u);
}

// ---- 14: an exec rig whose replies all fail their checksum --------------------------------

TEST(HostileInput, AnExecRigWithBadChecksumsIsReportedAsSuch) {
  ScratchDir dir;
  // Answers every request with a well-formed line whose CRC is wrong.
  WriteText(dir / "badcrc.sh",
            "#!/bin/sh\nwhile read -r line; do\n  seq=${line%% *}\n"
            "  echo \"$seq OK HELLO 1 bad 1.0 set,read,vent,ping,limits*0000\"\ndone\n");
  ::chmod((dir / "badcrc.sh").c_str(), 0755);
  const RunResult r = RunBounded("rig check --rig exec:./badcrc.sh", dir.path(), 60);
  ExpectError(r, 1, "replies arrived with bad checksums", "bad CRC rig");
  EXPECT_EQ(r.err.find("no answer to HELLO"), std::string::npos) << r.err;
}

// ---- 15: an output into a missing directory -------------------------------------------------

TEST(HostileInput, AnOutputIntoAMissingDirectoryIsAnInputErrorNamingIt) {
  ScratchDir dir;
  Inputs in(dir);
  const auto before = Listing(dir.path());
  for (const std::string args : {
           "predict --model an.json --targets t.csv --out no/such/p.csv",
           "train --data s.csv --out no/such/m.json --hidden 3 --epochs 5",
           "calibrate --data e.csv --out no/such/a.json",
           "collect elongation --out no/such/e.csv --repeats 1 --step 100",
           "collect elongation --out no/such/e.csv --repeats 1 --step 100 --resume",
           "trajectory figure8 --out no/such/t.csv",
       }) {
    ExpectError(RunBounded(args, dir.path()), 2, "no/such", args);
    EXPECT_EQ(Listing(dir.path()), before) << args;
  }
}

// ---- 16: resume ---------------------------------------------------------------------------

const char* const kGrid = "collect grid --levels 0:200:100 --repeats 3 --seed 5";  // 81 rows

// Every column of `a` and `b` but t_s, row by row, as text.
void ExpectSameButTime(const Csv& a, const Csv& b, const std::string& what) {
  ASSERT_EQ(a.header, b.header) << what;
  ASSERT_EQ(a.rows.size(), b.rows.size()) << what;
  const int ts = a.Col("t_s");
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    for (std::size_t c = 0; c < a.header.size(); ++c) {
      if (static_cast<int>(c) == ts) continue;
      EXPECT_EQ(a.rows[i][c], b.rows[i][c]) << what << ": row " << i << " column " << a.header[c];
    }
  }
}

TEST(HostileInput, ASecondResumedRunOnOneJournalIsRefusedNamingTheHolder) {
  ScratchDir dir;
  WriteText(dir / "g.csv.partial", "");
  const int fd = ::open((dir / "g.csv.partial").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const RunResult r = RunBounded(std::string(kGrid) + " --out g.csv --resume", dir.path());
  ExpectError(r, 2, "g.csv.partial", "locked journal");
  EXPECT_NE(r.err.find("process " + std::to_string(::getpid())), std::string::npos) << r.err;
  EXPECT_EQ(ReadText(dir / "g.csv.partial"), "") << "the locked journal was written to";
  ::close(fd);
  EXPECT_RUN_OK(RunBounded(std::string(kGrid) + " --out g.csv --resume", dir.path()));
  EXPECT_EQ(ReadCsv(dir / "g.csv").rows.size(), 81u);
  EXPECT_FALSE(fs::exists(dir.path() / "g.csv.partial"));
}

TEST(HostileInput, ATornJournalIsCutBackToItsLastWholeRowAndResumesAsIfUninterrupted) {
  ScratchDir dir;
  EXPECT_RUN_OK(RunBounded(std::string(kGrid) + " --out full.csv", dir.path()));
  const std::string full = ReadText(dir / "full.csv");
  const Csv full_csv = ParseCsv(full);
  ASSERT_EQ(full_csv.rows.size(), 81u);
  // The journal holds what the file holds, as far as it got: cut it inside
  // the comments, inside the header, after some rows, and inside a row.
  std::vector<std::size_t> cuts;
  const std::size_t header_at = full.find("p1_kpa");
  cuts.push_back(10);
  cuts.push_back(header_at + 5);
  std::size_t nl = header_at;
  for (int k = 0; k < 30; ++k) nl = full.find('\n', nl) + 1;
  cuts.push_back(nl);       // 29 whole rows
  cuts.push_back(nl + 7);   // and a torn one
  cuts.push_back(full.size() - 3);  // the last row torn
  for (std::size_t cut : cuts) {
    WriteText(dir / "r.csv.partial", full.substr(0, cut));
    const RunResult r = RunBounded(std::string(kGrid) + " --out r.csv --resume", dir.path());
    EXPECT_RUN_OK(r);
    ExpectSameButTime(ReadCsv(dir / "r.csv"), full_csv, "cut at byte " + std::to_string(cut));
    // The simulated rig replays the rows it skips, so even its clock agrees.
    EXPECT_EQ(ReadText(dir / "r.csv"), full) << "cut at byte " << cut;
    fs::remove(dir.path() / "r.csv");
  }
  // A journal damaged within (not at its end) is an input error naming the line.
  std::string damaged = full.substr(0, nl);
  const std::size_t row5 = [&] {
    std::size_t p = header_at;
    for (int k = 0; k < 5; ++k) p = full.find('\n', p) + 1;
    return p;
  }();
  damaged.replace(row5, 1, "x");
  WriteText(dir / "r.csv.partial", damaged);
  const RunResult bad = RunBounded(std::string(kGrid) + " --out r.csv --resume", dir.path());
  ExpectError(bad, 2, "r.csv.partial:", "damaged journal");
}

TEST(HostileInput, ACollectionKilledWithSigkillResumesToTheUninterruptedRun) {
  ScratchDir dir;
  const char* exe = std::getenv("SOFTIK_EXE");
  ASSERT_NE(exe, nullptr);
  EXPECT_RUN_OK(RunBounded(std::string(kGrid) + " --out full.csv", dir.path()));
  const Csv full = ReadCsv(dir / "full.csv");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (::chdir(dir.path().c_str()) != 0) ::_exit(127);
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execl(exe, exe, "collect", "grid", "--levels", "0:200:100", "--repeats", "3", "--seed", "5",
            "--out", "k.csv", "--resume", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Kill it once some rows are in the journal (or let it finish).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string j = ReadText(dir / "k.csv.partial");
    if (CountLines(j) >= 20) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const bool killed = WIFSIGNALED(status);
  EXPECT_RUN_OK(RunBounded(std::string(kGrid) + " --out k.csv --resume", dir.path()));
  ExpectSameButTime(ReadCsv(dir / "k.csv"), full, killed ? "killed and resumed" : "finished");
}

// ---- 17: large files ------------------------------------------------------------------------

TEST(HostileInput, ABadLineNearTheStartOfAHugeFileFailsAtOnce) {
  ScratchDir dir;
  // Line 3 is bad; after it 4 GiB of a sparse file nobody should read.
  const std::string head = "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n0,0,0,0,0,210\n20,20,20,0,0,oops\n";
  WriteText(dir / "huge.csv", head);
  ASSERT_EQ(::truncate((dir / "huge.csv").c_str(), static_cast<off_t>(4) << 30), 0);
  const auto t0 = std::chrono::steady_clock::now();
  ExpectError(RunBounded("calibrate --data huge.csv --out an.json", dir.path(), 60), 2, "huge.csv:3:",
              "calibrate");
  ExpectError(RunBounded("train --data huge.csv --out m.json", dir.path(), 60), 2, "huge.csv:3:", "train");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 30.0) << "a bad line 3 should not need the whole 4 GiB read";
  fs::remove(dir.path() / "huge.csv");
}

}  // namespace
}  // namespace softik::acceptance
