#include "calibrate_mag.hpp"

#include "registry_flags.hpp"

namespace plumb::cli {

void add_mag_flags(CLI::App& app, options::CalibrateSettings& settings) {
  add_registry_group(app, settings, options::calibrate_registry(), "mag");
}

}  // namespace plumb::cli
