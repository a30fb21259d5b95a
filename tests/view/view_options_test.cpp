// The live view's options: declared once in the registry (options::view_registry()), the
// README's table under "Live view" and the CLI's flags of record and view are its names.

#include <gtest/gtest.h>

#include <regex>

#include "plumb/options/option_registry.hpp"
#include "support/test_support.hpp"

namespace plumb::options {
namespace {

TEST(OptionRegistry, ViewTableIsTheRegistry) {
  const std::string readme = test::slurp(std::string(PLUMB_SOURCE_DIR) + "/README.md");
  const auto at = readme.find("### Live view:");
  ASSERT_NE(at, std::string::npos);
  const std::string part = readme.substr(at, readme.find("\n### ", at + 1) - at);
  std::vector<std::string> rows;
  const std::regex row(R"(\n\| `--([a-z-]+)` \|)");
  for (auto it = std::sregex_iterator(part.begin(), part.end(), row); it != std::sregex_iterator();
       ++it)
    rows.push_back((*it)[1]);
  std::vector<std::string> names;
  for (const auto& o : view_registry().options) names.push_back(o.name);
  EXPECT_EQ(rows, names);
}

TEST(OptionRegistry, ViewFlagsAreRecordsAndViews) {
  for (const char* command : {"record", "view"}) {
    const auto h = test::run_cli(std::string(command) + " --help");
    ASSERT_EQ(h.exit_code, 0) << h.err;
    for (const auto& o : view_registry().options)
      EXPECT_NE(h.out.find("--" + o.name), std::string::npos) << command << " --" << o.name;
  }
}

TEST(OptionRegistry, ViewDefaultsRoundTrip) {
  ViewSettings s;
  const auto& reg = view_registry();
  EXPECT_EQ(reg.find("view")->get(s), Value{});  // off
  reg.find("view")->set(s, std::string());       // --view alone
  EXPECT_TRUE(s.enabled);
  EXPECT_TRUE(s.address.empty());
  set_text(s, *reg.find("view"), "127.0.0.1:8080");
  EXPECT_EQ(s.address, "127.0.0.1:8080");
  reg.find("view")->set(s, Value{});
  EXPECT_FALSE(s.enabled);
  reg.find("view-any")->set(s, true);
  EXPECT_TRUE(s.any);
}

}  // namespace
}  // namespace plumb::options
