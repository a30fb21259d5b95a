#include "plumb/sim/still_simulator.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "plumb/core/error.hpp"
#include "plumb/io/atomic_file.hpp"
#include "plumb/sim/random.hpp"

namespace plumb::sim {

struct StillSimulator::Generators {
  explicit Generators(std::uint64_t seed)
      : accel_white(seed * 11 + 1),
        accel_walk(seed * 11 + 2),
        gyro_white(seed * 11 + 3),
        gyro_walk(seed * 11 + 4) {}
  std::mt19937_64 accel_white, accel_walk, gyro_white, gyro_walk;
  std::normal_distribution<double> nd;
  Eigen::Vector3d draw(std::mt19937_64& g) { return draw3(nd, g); }
};

bool StillOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(rate_hz > 0 && rate_hz <= 1e6)) return bad("the rate must be in (0, 1e6] Hz");
  if (!(duration_s > 0 && duration_s <= 3.2e7)) return bad("the length must be in (0, 1 year]");
  for (const Eigen::Vector3d* v :
       {&accel_noise_density, &accel_bias_walk, &gyro_noise_density, &gyro_bias_walk})
    if (!(v->minCoeff() >= 0 && v->allFinite())) return bad("noise figures must be >= 0");
  if (!(accel_counts_per_unit >= 0) || !(gyro_counts_per_unit >= 0))
    return bad("counts per unit must be >= 0 (0: physical units)");
  return true;
}

StillSimulator::StillSimulator(const StillOptions& options)
    : o_(options), gyro_bias_(options.gyro_bias), gen_(std::make_unique<Generators>(options.seed)) {
  require_valid(options, "still simulation options");
  PLUMB_ENSURE(o_.rate_hz > 0 && o_.duration_s > 0,
               "StillSimulator: rate and duration must be positive");
  total_ = static_cast<std::uint64_t>(std::floor(o_.duration_s * o_.rate_hz + 1e-9));
}

StillSimulator::~StillSimulator() = default;

bool StillSimulator::next(StillSample& s) {
  if (k_ >= total_) return false;
  const double sq = std::sqrt(o_.rate_hz);
  s.t_s = static_cast<double>(k_) / o_.rate_hz;
  s.accel = o_.accel_mean + accel_bias_ +
            o_.accel_noise_density.cwiseProduct(gen_->draw(gen_->accel_white)) * sq;
  s.gyro = gyro_bias_ + o_.gyro_noise_density.cwiseProduct(gen_->draw(gen_->gyro_white)) * sq;
  accel_bias_ += o_.accel_bias_walk.cwiseProduct(gen_->draw(gen_->accel_walk)) / sq;
  gyro_bias_ += o_.gyro_bias_walk.cwiseProduct(gen_->draw(gen_->gyro_walk)) / sq;
  if (o_.accel_counts_per_unit > 0) s.accel = (s.accel * o_.accel_counts_per_unit).array().round();
  if (o_.gyro_counts_per_unit > 0) s.gyro = (s.gyro * o_.gyro_counts_per_unit).array().round();
  ++k_;
  return true;
}

void write_still_csv(const StillOptions& options, const std::string& path,
                     const std::function<void(std::uint64_t, std::uint64_t)>& progress) {
  StillSimulator sim(options);
  io::AtomicFile f(path);  // a unique temporary, renamed into place whole; writes checked
  const std::string au = options.accel_counts_per_unit > 0
                             ? std::string("counts")
                             : std::string(to_string(options.accel_units));
  const std::string gu = options.gyro_counts_per_unit > 0
                             ? std::string("counts")
                             : std::string(to_string(options.gyro_units));
  std::string buf =
      fmt::format("t,ax [{0}],ay [{0}],az [{0}],gx [{1}],gy [{1}],gz [{1}]\n", au, gu);
  buf.reserve(1 << 21);
  StillSample s;
  std::uint64_t k = 0;
  const bool ai = options.accel_counts_per_unit > 0, gi = options.gyro_counts_per_unit > 0;
  while (sim.next(s)) {
    auto out = std::back_inserter(buf);
    fmt::format_to(out, "{:.6f}", s.t_s);
    for (int i = 0; i < 3; ++i)
      ai ? fmt::format_to(out, ",{:.0f}", s.accel[i]) : fmt::format_to(out, ",{:.9g}", s.accel[i]);
    for (int i = 0; i < 3; ++i)
      gi ? fmt::format_to(out, ",{:.0f}", s.gyro[i]) : fmt::format_to(out, ",{:.9g}", s.gyro[i]);
    buf += '\n';
    if (buf.size() > (1 << 20)) {
      f.write(buf);
      buf.clear();
    }
    if (progress && (++k & 0xffff) == 0) progress(k, sim.size());
  }
  f.write(buf);
  f.commit();
  if (progress) progress(sim.size(), sim.size());
}

}  // namespace plumb::sim
