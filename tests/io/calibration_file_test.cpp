// The calibration-file loader on hostile text (cases found by fuzz/calibration_file_fuzz.cpp):
// whatever the YAML holds, the answer is the calibration or one InputError naming the key.

#include "plumb/io/calibration_file.hpp"

#include <gtest/gtest.h>

#include <string>

#include "plumb/core/error.hpp"

namespace plumb {
namespace {

const std::string kHead = "format: plumb-calibration/1\n";
const std::string kGyro =
    "gyroscope:\n  input_units: counts\n  output_units: rad/s\n  bias: [1, 2, 3]\n"
    "  matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n";

// The InputError's message, or "accepted".
std::string refusal(const std::string& text) {
  try {
    io::parse_calibration(text, "c.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(CalibrationFile, AWellFormedBlockIsAccepted) { EXPECT_EQ(refusal(kHead + kGyro), "accepted"); }

TEST(CalibrationFile, AListOrMappingWhereTextBelongsIsAnInputError) {
  // Found by fuzzing: yaml-cpp's conversion exception escaped as an internal error.
  EXPECT_EQ(refusal("format: {a: 1}\n" + kGyro),
            "c.yaml: format: expected a single value (line 1)");
  EXPECT_EQ(refusal(kHead + "generator: [1, 2]\n" + kGyro),
            "c.yaml: generator: expected a single value (line 2)");
  EXPECT_EQ(refusal(kHead + "[1]: x\n" + kGyro),
            "c.yaml: top level key: expected a single value (line 2)");
  EXPECT_EQ(refusal(kHead + "gyroscope: [1, 2]\n"),
            "c.yaml: gyroscope: expected a mapping of keys (line 2)");
  EXPECT_EQ(refusal(kHead + "gyroscope:\n  input_units: [counts]\n"),
            "c.yaml: gyroscope.input_units: expected a single value (line 3)");
}

TEST(CalibrationFile, NonFiniteNumbersAndBadCountsAreRefused) {
  std::string g = kGyro;
  g.replace(g.find("[1, 2, 3]"), 9, "[.nan, 2, 3]");
  EXPECT_EQ(refusal(kHead + g), "c.yaml: gyroscope.bias: expected a finite number (line 5)");
  for (const char* motions : {"-1", "1e300", "2.5", ".inf"}) {
    const std::string fit = std::string("  fit: {motions: ") + motions +
                            ", residual_before_deg: 1, residual_after_deg: 0.5}\n";
    EXPECT_NE(refusal(kHead + kGyro + fit).find("gyroscope.fit.motions: expected a"),
              std::string::npos)
        << motions;
  }
}

TEST(CalibrationFile, AMalformedSigmaIsAnInputError) {
  // Found by fuzzing: the error thrown halfway through Eigen's comma initializer aborted.
  const std::string acc =
      "accelerometer:\n  input_units: counts\n  output_units: g\n  bias: [1, 2, 3]\n"
      "  scale: [1, 1, 1]\n  sigma: {bias: [1, 1, 1], scale: [1, 1, 1], nonorthogonality: x}\n";
  EXPECT_EQ(refusal(kHead + acc),
            "c.yaml: accelerometer.sigma.nonorthogonality: expected a list of 3 numbers (line 7)");
}

TEST(CalibrationFile, NestingThatWouldExhaustTheStackIsRefusedFirst) {
  EXPECT_EQ(refusal(kHead + "x: " + std::string(100000, '[')),
            "c.yaml: line 2: nested deeper than 64 levels: not a plumb calibration file");
  std::string dashes;
  for (int i = 0; i < 1000; ++i) dashes += "- ";
  EXPECT_EQ(refusal(kHead + dashes + "x\n"),
            "c.yaml: line 2: nested deeper than 64 levels: not a plumb calibration file");
  std::string indented = kHead;
  for (int i = 0; i < 300; ++i) indented += std::string(i, ' ') + "k" + std::to_string(i) + ":\n";
  EXPECT_NE(refusal(indented).find("nested deeper than 64 levels"), std::string::npos);
  // Brackets inside quoted text and comments, and an apostrophe, are not nesting.
  EXPECT_EQ(refusal(kHead + "generator: \"" + std::string(200, '[') + "\"  # " +
                    std::string(200, '{') + "\n" + kGyro),
            "accepted");
  EXPECT_EQ(refusal(kHead + "generator: plumb's own\n" + kGyro), "accepted");
}

TEST(CalibrationFile, TooLargeIsRefusedBeforeParsing) {
  EXPECT_EQ(refusal(kHead + kGyro + "# " + std::string(2 << 20, 'x') + "\n"),
            "c.yaml: larger than 1048576 bytes: not a plumb calibration file");
}

}  // namespace
}  // namespace plumb
