#include "core/file_util.h"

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
    EXPECT_EQ(e.exit_status(), 1);
  }
  EXPECT_EQ(dir.FileCount(), 0u);
}

}  // namespace
}  // namespace softik
