// The rig protocol's pure encoding and decoding (hw/protocol.h).
#include "hw/protocol.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <type_traits>

#include "test_util.h"

namespace softik::protocol {
namespace {

TEST(Crc16, MatchesTheCcittFalseCheckValue) {
  EXPECT_EQ(Crc16("123456789"), 0x29B1);
  EXPECT_EQ(Crc16(""), 0xFFFF);
  EXPECT_NE(Crc16("1 PING"), Crc16("1 PINH"));
}

TEST(Encode, RequestsHaveSeqVerbAndChecksum) {
  const std::string ping = EncodeRequest(7, Verb::kPing);
  char expect[32];
  std::snprintf(expect, sizeof expect, "7 PING*%04X\n", Crc16("7 PING"));
  EXPECT_EQ(ping, expect);
  PressureLimits limits;
  const auto sp = SetPoint::Make(Vec3(40, 0, 120.5), limits);
  ASSERT_TRUE(sp.has_value());
  const std::string set = EncodeSet(65535, *sp);
  EXPECT_EQ(set.substr(0, set.find('*')), "65535 SET 40.000 0.000 120.500");
  Message m;
  std::string why;
  ASSERT_TRUE(DecodeMessage(set, &m, &why)) << why;
  EXPECT_EQ(m.seq, 65535);
  EXPECT_EQ(m.words, (std::vector<std::string>{"SET", "40.000", "0.000", "120.500"}));
  EXPECT_EQ(Request(Verb::kVent).name(), "VENT");
  EXPECT_EQ(Request(*sp).name(), "SET");
  EXPECT_EQ(Request(*sp).Encode(3), EncodeSet(3, *sp));
}

// The structure that keeps pressures above the limit off the wire: a SET
// request can only be made from a SetPoint, and a SetPoint only by Make().
static_assert(!std::is_default_constructible_v<SetPoint>);
static_assert(!std::is_constructible_v<SetPoint, Vec3>);
static_assert(!std::is_constructible_v<Request, std::string>);
static_assert(!std::is_constructible_v<Request, Vec3>);

TEST(SetPoint, ExistsOnlyWithinTheLimits) {
  const PressureLimits limits{0, 200};
  EXPECT_FALSE(SetPoint::Make(Vec3(200.0001, 0, 0), limits));
  EXPECT_FALSE(SetPoint::Make(Vec3(0, -0.001, 0), limits));
  EXPECT_FALSE(SetPoint::Make(Vec3(0, 0, std::nan("")), limits));
  EXPECT_FALSE(SetPoint::Make(Vec3(std::numeric_limits<double>::infinity(), 0, 0), limits));
  EXPECT_FALSE(SetPoint::Make(Vec3(1e300, 0, 0), limits));
  EXPECT_FALSE(SetPoint::Make(Vec3(0, 0, 0), PressureLimits{10, 5}));  // invalid limits
  ASSERT_TRUE(SetPoint::Make(Vec3(200, 0, 0), limits));
  EXPECT_EQ(SetPoint::Make(Vec3(200, 0, 0), limits)->milli_kpa()[0], 200000);
}

// Found by fuzzing (tests/fuzz/fuzz_protocol): limits beyond the int64
// milli-kPa range overflowed a conversion (undefined behaviour), which on
// x86 refused every pressure within them.
TEST(SetPoint, LimitsBeyondTheWireRangeStillGiveExactSetPoints) {
  const PressureLimits huge{0, 7.4e97};
  const auto sp = SetPoint::Make(Vec3(0, 40, 120.5), huge);
  ASSERT_TRUE(sp);
  EXPECT_EQ(sp->milli_kpa(), (std::array<std::int64_t, 3>{0, 40000, 120500}));
  const auto low = SetPoint::Make(Vec3(-1, -2, -3), PressureLimits{-1e300, 0});
  ASSERT_TRUE(low);
  EXPECT_EQ(low->milli_kpa()[2], -3000);
  // A pressure the wire's integers cannot carry is refused, not altered.
  EXPECT_FALSE(SetPoint::Make(Vec3(1e20, 0, 0), huge));
}

TEST(SetPoint, RoundsInwardsAtALimitThatIsNotOnTheGrid) {
  const PressureLimits limits{-0.0004, 199.9996};
  const auto sp = SetPoint::Make(Vec3(199.9996, -0.0004, 100.00049), limits);
  ASSERT_TRUE(sp);
  EXPECT_EQ(sp->milli_kpa()[0], 199999);  // not 200000, which would exceed the limit
  EXPECT_EQ(sp->milli_kpa()[1], 0);
  EXPECT_EQ(sp->milli_kpa()[2], 100000);
  EXPECT_TRUE(limits.Contains(sp->kpa()));
}

TEST(SetPoint, RandomPressuresNeverEncodeOutsideTheLimits) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-500, 500);
  int made = 0;
  for (int i = 0; i < 20000; ++i) {
    double a = u(rng), b = u(rng);
    const PressureLimits limits{std::min(a, b), std::max(a, b)};
    const Vec3 p(u(rng), u(rng), u(rng));
    const auto sp = SetPoint::Make(p, limits);
    ASSERT_EQ(sp.has_value(), limits.Contains(p) && limits.IsValid(nullptr) &&
                                  std::ceil(limits.min_kpa * 1000 - 1e-6) <=
                                      std::floor(limits.max_kpa * 1000 + 1e-6));
    if (!sp) continue;
    ++made;
    // What goes on the wire, parsed back, is within the limits.
    Message m;
    ASSERT_TRUE(DecodeMessage(EncodeSet(1, *sp), &m, nullptr));
    for (int k = 0; k < 3; ++k) {
      const double v = std::stod(m.words[static_cast<std::size_t>(k + 1)]);
      EXPECT_GE(v, limits.min_kpa);
      EXPECT_LE(v, limits.max_kpa);
      EXPECT_NEAR(v, p[k], 0.0005 + 1e-9);
    }
  }
  EXPECT_GT(made, 100);
}

TEST(Decode, RejectsDamagedLines) {
  const std::string good = EncodeRequest(12, Verb::kRead);
  Message m;
  std::string why;
  ASSERT_TRUE(DecodeMessage(good, &m, &why));
  std::string lower = good;
  for (char& c : lower) c = static_cast<char>(std::tolower(c));
  lower.replace(0, lower.find('*'), "12 READ");
  EXPECT_TRUE(DecodeMessage(lower, &m, &why)) << "lowercase hex is accepted";
  EXPECT_TRUE(DecodeMessage(good.substr(0, good.size() - 1) + "\r\n", &m, &why));
  std::string flipped = good;
  flipped[1] = '3';
  EXPECT_FALSE(DecodeMessage(flipped, &m, &why));
  EXPECT_EQ(why, "checksum mismatch");
  EXPECT_FALSE(DecodeMessage("12 READ", &m, &why));
  EXPECT_FALSE(DecodeMessage(good.substr(0, good.size() - 3), &m, &why));  // truncated
  EXPECT_FALSE(DecodeMessage("", &m, &why));
  EXPECT_FALSE(DecodeMessage(EncodeMessage({0, {std::string(120, 'A')}}), &m, &why));
  EXPECT_EQ(why, "line too long");
  // The checksum is right but the contents are not.
  auto with_crc = [](const std::string& body) {
    char crc[8];
    std::snprintf(crc, sizeof crc, "*%04X", Crc16(body));
    return body + crc;
  };
  EXPECT_FALSE(DecodeMessage(with_crc("READ"), &m, &why));
  EXPECT_FALSE(DecodeMessage(with_crc("70000 READ"), &m, &why));
  EXPECT_FALSE(DecodeMessage(with_crc("12"), &m, &why));
  EXPECT_FALSE(DecodeMessage(with_crc("12 RE\x01" "AD"), &m, &why));
}

TEST(Decode, RepliesErrorsAndEvents) {
  Reply r;
  std::string why;
  ASSERT_TRUE(DecodeReply(EncodeMessage({5, {"OK", "READ", "1.5", "2", "-3.25"}}), &r, &why));
  EXPECT_EQ(r.kind, Reply::Kind::kOk);
  EXPECT_EQ(r.seq, 5);
  EXPECT_EQ(r.verb, "READ");
  std::vector<double> v;
  ASSERT_TRUE(ReplyNumbers(r, 0, &v));
  EXPECT_EQ(v, (std::vector<double>{1.5, 2, -3.25}));
  ASSERT_TRUE(DecodeReply(EncodeMessage({5, {"ERR", "4", "LIMIT"}}), &r, &why));
  EXPECT_EQ(r.kind, Reply::Kind::kErr);
  EXPECT_EQ(r.code, ErrorCode::kLimit);
  ASSERT_TRUE(DecodeReply(EncodeMessage({0, {"EVT", "WATCHDOG"}}), &r, &why));
  EXPECT_EQ(r.kind, Reply::Kind::kEvent);
  EXPECT_EQ(r.verb, "WATCHDOG");
  EXPECT_FALSE(DecodeReply(EncodeMessage({5, {"ERR", "x4", "LIMIT"}}), &r, &why));
  EXPECT_FALSE(DecodeReply(EncodeMessage({5, {"MAYBE", "READ"}}), &r, &why));
  ASSERT_TRUE(DecodeReply(EncodeMessage({5, {"OK", "READ", "nan", "1", "2"}}), &r, &why));
  EXPECT_FALSE(ReplyNumbers(r, 0, &v));
}

TEST(FormatMilli, ThreeDecimals) {
  EXPECT_EQ(FormatMilli(0), "0.000");
  EXPECT_EQ(FormatMilli(200000), "200.000");
  EXPECT_EQ(FormatMilli(-1500), "-1.500");
  EXPECT_EQ(FormatMilli(7), "0.007");
}

}  // namespace
}  // namespace softik::protocol

namespace softik::protocol {
namespace {

// The example exchange in hw/PROTOCOL.md, line for line.
TEST(ProtocolDoc, TheExampleLinesAreValid) {
  const std::string doc = softik::testing::ReadText(std::string(SOFTIK_SOURCE_DIR) + "/hw/PROTOCOL.md");
  int checked = 0;
  for (const char* line : {"1 HELLO*7DF0", "1 OK HELLO 1 softik-valves 1.0.0 set,read,vent,ping,limits*1E6C",
                           "2 SET 40.000 0.000 120.500*631B", "2 OK SET 40.000 0.000 120.500*F826",
                           "3 SET 250.000 0.000 0.000*5CE0", "3 ERR 4 LIMIT*AE12", "0 EVT WATCHDOG*EF1F"}) {
    EXPECT_NE(doc.find(line), std::string::npos) << line;
    Message m;
    std::string why;
    EXPECT_TRUE(DecodeMessage(line, &m, &why)) << line << ": " << why;
    ++checked;
  }
  EXPECT_EQ(checked, 7);
  // And the host encodes the requests exactly so.
  EXPECT_EQ(EncodeRequest(1, Verb::kHello), "1 HELLO*7DF0\n");
  EXPECT_EQ(EncodeSet(2, *SetPoint::Make(Vec3(40, 0, 120.5), PressureLimits{})),
            "2 SET 40.000 0.000 120.500*631B\n");
}

}  // namespace
}  // namespace softik::protocol
