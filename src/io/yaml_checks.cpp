#include "yaml_checks.hpp"

#include <fmt/format.h>
#include <yaml-cpp/eventhandler.h>

#include <map>
#include <sstream>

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

// Records the first anchor or alias of a document's events.
class AliasFinder : public YAML::EventHandler {
 public:
  int line = 0;  ///< of the first anchor or alias, 1-based; 0: none
  bool alias = false;

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t a) override { anchored(m, a); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { found(m, true); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                const std::string&) override {
    anchored(m, a);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                       YAML::EmitterStyle::value) override {
    anchored(m, a);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                  YAML::EmitterStyle::value) override {
    anchored(m, a);
  }
  void OnMapEnd() override {}

 private:
  void anchored(const YAML::Mark& m, YAML::anchor_t a) {
    if (a != YAML::NullAnchor) found(m, false);
  }
  void found(const YAML::Mark& m, bool is_alias) {
    if (line != 0) return;
    line = m.line + 1;
    alias = is_alias;
  }
};

}  // namespace

void refuse_aliases(const std::string& text, const std::string& source) {
  // Anchors and aliases are both marked by a character plain numbers and names never hold.
  if (text.find_first_of("&*") == std::string::npos) return;
  std::istringstream in(text);
  AliasFinder finder;
  try {
    YAML::Parser parser(in);
    while (finder.line == 0 && parser.HandleNextDocument(finder)) {
    }
  } catch (const YAML::Exception& e) {
    throw InputError(
        fmt::format("{}: line {}: not valid YAML: {}", source, e.mark.line + 1, e.msg));
  }
  if (finder.line != 0)
    throw InputError(
        fmt::format("{}: line {}: YAML {} not accepted (plumb's files never use "
                    "them; write the values out)",
                    source, finder.line, finder.alias ? "aliases are" : "anchors are"));
}

void refuse_duplicate_keys(const YAML::Node& root, const std::string& source) {
  check_node(root, source);
}

}  // namespace plumb::io::detail
