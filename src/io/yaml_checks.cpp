#include "yaml_checks.hpp"

#include <fmt/format.h>

#include <map>

#include "plumb/core/error.hpp"

namespace plumb::io::detail {
namespace {

// Depth-first; a calibration is a few levels deep, and yaml-cpp's own nesting limit bounds it.
void check_node(const YAML::Node& node, const std::string& source) {
  if (node.IsSequence()) {
    for (const auto& item : node) check_node(item, source);
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> first_line;
  for (const auto& kv : node) {
    if (kv.first.IsScalar()) {
      const int line = kv.first.Mark().line + 1;
      const auto [it, fresh] = first_line.emplace(kv.first.Scalar(), line);
      if (!fresh)
        throw InputError(
            fmt::format("{}: line {}: key '{}' given twice (first at line {}); keep one", source,
                        line, kv.first.Scalar(), it->second));
    }
    check_node(kv.second, source);
  }
}

}  // namespace

void refuse_duplicate_keys(const YAML::Node& root, const std::string& source) {
  check_node(root, source);
}

}  // namespace plumb::io::detail
