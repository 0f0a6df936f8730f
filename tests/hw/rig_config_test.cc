#include "hw/rig_config.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "test_util.h"

namespace softik {
namespace {

std::string ParseError(const std::string& text) {
  try {
    ParseRigConfig("rig.json", text);
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    return e.what();
  }
  return "no error";
}

TEST(RigConfigTest, DefaultsAreValidAndDocumentedGeometry) {
  RigConfig c;
  std::string error;
  EXPECT_TRUE(c.IsValid(&error)) << error;
  EXPECT_EQ(c.geometry.body_length_mm, 190.0);
  EXPECT_EQ(c.geometry.cap_length_mm, 20.0);
  EXPECT_EQ(c.geometry.length_at_rest_mm(), 210.0);
  EXPECT_EQ(c.geometry.chamber_offset_mm, 10.0);
  EXPECT_GT(c.geometry.body_area_mm2(), 0.0);
}

TEST(RigConfigTest, OverridesASubset) {
  const RigConfig c = ParseRigConfig(
      "rig.json",
      R"({"geometry": {"body_length_mm": 150}, "build": {"seed": 9}, "pressure": {"ripple_kpa": 0}})");
  EXPECT_EQ(c.geometry.body_length_mm, 150.0);
  EXPECT_EQ(c.build.seed, 9u);
  EXPECT_EQ(c.pressure.ripple_kpa, 0.0);
  EXPECT_EQ(c.geometry.cap_length_mm, 20.0);  // untouched default
}

TEST(RigConfigTest, RoundTripsThroughJson) {
  RigConfig c;
  c.material.yeoh_c2_mpa = 0.125;
  c.pressure.play_widths_kpa = {2.0};
  c.pressure.play_weights = {1.0};
  const RigConfig back = ParseRigConfig("x.json", RigConfigToJson(c));
  EXPECT_EQ(RigConfigToJson(back), RigConfigToJson(c));
}

TEST(RigConfigTest, MalformedJsonNamesLineAndColumn) {
  EXPECT_EQ(ParseError("{\n  \"geometry\": {\"body_length_mm\": 19x0}\n}").substr(0, 14),
            "rig.json:2:36:");
  EXPECT_NE(ParseError("{\"geometry\": ").find("rig.json:1:"), std::string::npos);
}

TEST(RigConfigTest, RejectsUnknownKeysWrongTypesAndBadValues) {
  EXPECT_EQ(ParseError("{\n \"geometry\": {\n  \"body_lenght_mm\": 190}}"),
            "rig.json:3:3: unknown key 'geometry.body_lenght_mm'");
  EXPECT_EQ(ParseError("{\"gemetry\": {}}"), "rig.json:1:2: unknown key 'gemetry'");
  EXPECT_EQ(ParseError("{\"material\": {\"yeoh_c1_mpa\": \"soft\"}}"),
            "rig.json:1:15: material.yeoh_c1_mpa: expected a number");
  EXPECT_NE(ParseError("{\"material\": {\"yeoh_c2_mpa\": -1}}").find("strain-stiffening"),
            std::string::npos);
  EXPECT_NE(ParseError("{\"solver\": {\"elements\": 2.5}}").find("expected an integer"),
            std::string::npos);
  EXPECT_NE(ParseError("[1, 2]").find("expected a JSON object"), std::string::npos);
  EXPECT_NE(ParseError("{\"geometry\": {\"chamber_radius_mm\": 9}}").find("rig.json:1:2:"),
            std::string::npos);
}

TEST(RigConfigTest, LoadNamesAMissingFile) {
  try {
    LoadRigConfig("/nonexistent/rig.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rig.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace softik
