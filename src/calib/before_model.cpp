#include "plumb/calib/before_model.hpp"

namespace plumb::calib {

std::string_view to_string(BeforeModel b) {
  switch (b) {
    case BeforeModel::kIdentity:
      return "identity";
    case BeforeModel::kSphereFit:
      return "sphere fit";
    case BeforeModel::kScaleOnly:
      return "scale only";
  }
  return "unknown";
}

}  // namespace plumb::calib
