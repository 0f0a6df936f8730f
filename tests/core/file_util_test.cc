#include "core/file_util.h"

#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "core/error.h"
#include "test_util.h"

namespace softik {
namespace {

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(WriteFileAtomic, ReplacesWholeAndLeavesNoTemporary) {
  testing::ScratchDir dir;
  WriteFileAtomic(dir / "a.txt", "first");
  WriteFileAtomic(dir / "a.txt", "second");
  EXPECT_EQ(testing::ReadText(dir / "a.txt"), "second");
  EXPECT_EQ(dir.FileCount(), 1u);
  EXPECT_EQ(Sha256OfFile(dir / "a.txt"), Sha256Hex("second"));
}

TEST(WriteFileAtomic, FailsCleanlyInAMissingDirectory) {
  testing::ScratchDir dir;
  try {
    WriteFileAtomic(dir / "no/such/dir/a.txt", "x");
    FAIL();
  } catch (const Error& e) {
    // The user named a directory that is not there: an input error naming it.
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("no/such/dir' does not exist"), std::string::npos) << e.what();
  }
  EXPECT_EQ(dir.FileCount(), 0u);
}

}  // namespace
}  // namespace softik

namespace softik {
namespace {

TEST(OpenInputFile, RefusesAFifoAtOnceAndReadsRegularFiles) {
  testing::ScratchDir dir;
  ASSERT_EQ(::mkfifo((dir / "pipe").c_str(), 0600), 0);
  try {
    ReadFileOrThrow(dir / "pipe");  // would block for a writer if opened plainly
    FAIL() << "a FIFO was read";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("pipe: is a FIFO"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Sha256OfFile(dir / "pipe"), Error);
  EXPECT_THROW(ReadFileOrThrow("/dev/null"), Error);  // a character device
  testing::WriteText(dir / "a.txt", std::string(200000, 'x'));
  EXPECT_EQ(ReadFileOrThrow(dir / "a.txt").size(), 200000u);
  EXPECT_EQ(Sha256OfFile(dir / "a.txt"), Sha256Hex(std::string(200000, 'x')));
}

TEST(CheckOutputFile, RefusesAnInputUnderAnyNameAndAMissingDirectory) {
  testing::ScratchDir dir;
  testing::WriteText(dir / "in.csv", "a\n1\n");
  ASSERT_EQ(::link((dir / "in.csv").c_str(), (dir / "hard.csv").c_str()), 0);
  for (const std::string& out : {dir / "in.csv", dir / "hard.csv", dir.path().string() + "/./in.csv"}) {
    try {
      CheckOutputFile("--out", out, {{"--data", dir / "in.csv"}});
      FAIL() << out;
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_status(), 2);
      EXPECT_NE(std::string(e.what()).find("same file as --data"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(CheckOutputFile("--out", dir / "new.csv", {{"--data", dir / "in.csv"}}));
  EXPECT_NO_THROW(CheckOutputFile("--out", dir / "other.csv", {{"--data", ""}}));
  try {
    CheckOutputFile("--out", dir / "no/such/out.csv", {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  try {
    WriteFileAtomic(dir / "no/such/out.csv", "x");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("no/such/out.csv"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace softik
