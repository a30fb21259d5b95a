// The gyroscope problem built once and the fits that are pure functions of it.

#include "plumb/calib/gyro_problem.hpp"

#include <gtest/gtest.h>

#include <future>
#include <stdexcept>

#include "plumb/sim/protocol_simulator.hpp"
#include "support/protocol_options.hpp"

namespace plumb::calib {
namespace {

// 24 poses at 100 Hz with noise and a MEMS-like g-sensitivity, so every candidate has
// something to fit.
struct Recording {
  sim::ProtocolRecording rec;
  AccelCalibration accel;
};

const Recording& recording() {
  static const Recording r = [] {
    auto o = test::physical_protocol(100, 24);
    o.accel_noise_density = 100e-6;
    o.gyro_noise_density = 0.005 / kDegPerRad;
    o.gyro.g_sensitivity << 1.6e-5, 6.1e-5, 1.36e-4, -2.65e-4, 1.7e-5, 1.74e-4, -1.40e-4, -1.67e-4,
        4.9e-5;
    Recording out{sim::simulate_protocol(o), {}};
    out.accel = calibrate_accel(out.rec.log, {});
    return out;
  }();
  return r;
}

// Every figure a fit reports, compared exactly.
void expect_identical(const GyroCalibration& a, const GyroCalibration& b) {
  EXPECT_EQ(a.model.matrix, b.model.matrix);
  EXPECT_EQ(a.model.bias, b.model.bias);
  EXPECT_EQ(a.model.g_sensitivity, b.model.g_sensitivity);
  EXPECT_EQ(a.initial.matrix, b.initial.matrix);
  EXPECT_EQ(a.sigma, b.sigma);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.rms_before_deg, b.rms_before_deg);
  EXPECT_EQ(a.rms_after_deg, b.rms_after_deg);
  EXPECT_EQ(a.motions_used, b.motions_used);
  ASSERT_EQ(a.motions.size(), b.motions.size());
  for (std::size_t i = 0; i < a.motions.size(); ++i) {
    EXPECT_EQ(a.motions[i].residual_after_deg, b.motions[i].residual_after_deg) << i;
    EXPECT_EQ(a.motions[i].used, b.motions[i].used) << i;
  }
  EXPECT_EQ(a.status, b.status);
  ASSERT_EQ(a.diagnostics.size(), b.diagnostics.size());
  for (std::size_t i = 0; i < a.diagnostics.size(); ++i) {
    EXPECT_EQ(a.diagnostics[i].code, b.diagnostics[i].code);
    EXPECT_EQ(a.diagnostics[i].message, b.diagnostics[i].message);
    EXPECT_EQ(a.diagnostics[i].values, b.diagnostics[i].values);
  }
}

// One thread per solve: Ceres sums the cost of blocks evaluated on several threads in the order
// the threads finish, which may move a last bit.
GyroCalibrationOptions one_thread() {
  GyroCalibrationOptions o;
  o.num_threads = 1;
  return o;
}

TEST(GyroProblem, FittingTheSameProblemTwiceGivesIdenticalResults) {
  const auto& r = recording();
  const GyroCalibrationOptions o = one_thread();
  const GyroProblem problem(r.rec.log, r.accel, o);
  EXPECT_EQ(problem.source(), r.rec.log.source);
  EXPECT_GT(problem.motions(), 20u);
  for (const GyroModelSpec spec :
       {GyroModelSpec{}, GyroModelSpec{true, false, false}, GyroModelSpec{false, true, false},
        GyroModelSpec{true, true, false}}) {
    SCOPED_TRACE(spec.name());
    expect_identical(fit_gyro(problem, spec, o), fit_gyro(problem, spec, o));
  }
}

TEST(GyroProblem, FitsOfOneProblemRunSideBySide) {
  const auto& r = recording();
  const GyroCalibrationOptions o = one_thread();
  const GyroProblem problem(r.rec.log, r.accel, o);
  const GyroModelSpec spec{true, true, false};
  auto a = std::async(std::launch::async, [&] { return fit_gyro(problem, spec, o); });
  auto b = std::async(std::launch::async, [&] { return fit_gyro(problem, spec, o); });
  expect_identical(a.get(), b.get());
}

TEST(GyroProblem, ACandidateFittedAloneEqualsTheSameCandidateInTheChoice) {
  const auto& r = recording();
  const GyroCalibrationOptions o = one_thread();
  const GyroProblem problem(r.rec.log, r.accel, o);
  const GyroCalibration chosen = choose_gyro_model(problem, o);
  ASSERT_TRUE(chosen.model_choice);
  const auto& trials = chosen.model_choice->trials;
  ASSERT_EQ(trials.size(), 4u);
  for (const auto& t : trials) {
    SCOPED_TRACE(t.name());
    ASSERT_TRUE(t.model);
    const GyroModelSpec spec{t.g_sensitive, t.fit_bias, false};
    EXPECT_EQ(spec.name(), t.name());
    const GyroCalibration alone = fit_gyro(problem, spec, o);
    EXPECT_EQ(alone.model.matrix, t.model->matrix);
    EXPECT_EQ(alone.model.bias, t.model->bias);
    EXPECT_EQ(alone.model.g_sensitivity, t.model->g_sensitivity);
    EXPECT_EQ(alone.rms_after_deg, t.rms_fit_deg);
  }
  const auto& c = trials[chosen.model_choice->chosen];
  expect_identical(fit_gyro(problem, {c.g_sensitive, c.fit_bias, false}, o), [&] {
    GyroCalibration g = chosen;
    g.model_choice.reset();
    return g;
  }());
}

TEST(GyroProblem, TheEntryPointIsTheProblemAndItsChoice) {
  const auto& r = recording();
  GyroCalibrationOptions o;
  const GyroCalibration entry = calibrate_gyro(r.rec.log, r.accel, o);
  const GyroCalibration direct = choose_gyro_model(GyroProblem(r.rec.log, r.accel, o), o);
  expect_identical(entry, direct);
  ASSERT_TRUE(entry.model_choice && direct.model_choice);
  EXPECT_EQ(entry.model_choice->chosen, direct.model_choice->chosen);
}

TEST(GyroProblem, OneThreadOrTwoGiveTheSameChoice) {
  const auto& r = recording();
  const GyroCalibrationOptions one = one_thread();
  GyroCalibrationOptions two;
  two.num_threads = 2;  // two groups at once, each solve on one thread
  const GyroProblem problem(r.rec.log, r.accel, two);
  const auto a = choose_gyro_model(problem, one);
  const auto b = choose_gyro_model(problem, two);
  ASSERT_TRUE(a.model_choice && b.model_choice);
  EXPECT_EQ(a.model_choice->chosen, b.model_choice->chosen);
  EXPECT_EQ(a.model.matrix, b.model.matrix);
}

TEST(GyroProblem, AModelTheProblemWasNotBuiltForIsALogicError) {
  const auto& r = recording();
  GyroCalibrationOptions matrix_only;
  matrix_only.choose_model = false;
  const GyroProblem problem(r.rec.log, r.accel, matrix_only);
  EXPECT_THROW((void)fit_gyro(problem, {true, false, false}, matrix_only), std::logic_error);
}

}  // namespace
}  // namespace plumb::calib
