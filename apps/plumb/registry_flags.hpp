#pragma once
// The CLI's flags generated from the option registry (plumb/options/option_registry.hpp):
// each registry option becomes one CLI11 flag with the registry's name, help, choices and
// default, setting its field in a settings struct the subcommand owns. Flags that only the
// CLI has (-o, --report, --json, ...) are added by each subcommand beside these.

#include <CLI/CLI.hpp>
#include <string>
#include <string_view>

#include "common.hpp"
#include "plumb/core/error.hpp"
#include "plumb/options/option_registry.hpp"

namespace plumb::cli {

/// The spelling CLI11 takes: "-q,--quiet", "--acc-model".
template <typename S>
std::string flag_spelling(const options::Option<S>& o) {
  std::string s = o.short_name ? std::string("-") + o.short_name + "," : std::string();
  return s + "--" + o.name;
}

/// A choice validator: the choices shown ({a,b,c}), aliases accepted too.
template <typename S>
CLI::Validator choice_validator(const options::Option<S>& o) {
  if (o.aliases.empty()) return CLI::IsMember(o.choices);
  std::string shown = "{";
  for (const auto& c : o.choices) shown += (shown.size() > 1 ? "," : "") + c;
  shown += "}";
  return CLI::Validator(
      [&o, shown](std::string& s) {
        return options::resolve_choice(o, s).empty() ? s + " not in " + shown : std::string();
      },
      shown);
}

/// Adds `o` to `app`, bound to `settings` (which must outlive the parse).
template <typename S>
CLI::Option* add_registry_flag(CLI::App& app, S& settings, const options::Option<S>& o) {
  using options::Kind;
  const std::string flag = flag_spelling(o), name = "--" + o.name;
  // The registry's setters say what they expected as an InputError; on the command line that
  // is a usage error naming the flag.
  auto set = [&settings, &o, name](const options::Value& v) {
    try {
      o.set(settings, v);
    } catch (const InputError& e) {
      throw CLI::ValidationError(name, e.what());
    }
  };
  CLI::Option* opt = nullptr;
  switch (o.kind) {
    case Kind::kFlag:
      return app.add_flag_callback(
          flag, [set] { set(true); }, o.help);
    case Kind::kNumber:
      opt = app.add_option_function<double>(
          flag, [set](const double& v) { set(v); }, o.help);
      break;
    case Kind::kInteger:
      opt = app.add_option_function<int>(
          flag, [set](const int& v) { set(static_cast<double>(v)); }, o.help);
      break;
    case Kind::kChoice:
      opt = app.add_option_function<std::string>(
          flag, [set, &o](const std::string& s) { set(options::resolve_choice(o, s)); }, o.help);
      opt->check(choice_validator(o));
      break;
    case Kind::kText:
    case Kind::kPath:
    case Kind::kUnits:
      opt = app.add_option_function<std::string>(
          flag, [set](const std::string& s) { set(s); }, o.help);
      break;
  }
  switch (o.check) {
    case options::Check::kNone:
      break;
    case options::Check::kPositive:
      opt->check(positive());
      break;
    case options::Check::kNonNegative:
      opt->check(non_negative());
      break;
    case options::Check::kRange:
      if (o.kind == Kind::kInteger)
        opt->check(CLI::Range(static_cast<int>(o.lo), static_cast<int>(o.hi)));
      else
        opt->check(CLI::Range(o.lo, o.hi));
      break;
  }
  if (const std::string d = options::default_text(o); !d.empty()) opt->default_str(d);
  return opt;
}

/// Adds every option of `group` in `registry`, in order, but those named in `skip`.
template <typename S>
void add_registry_group(CLI::App& app, S& settings, const options::Registry<S>& registry,
                        std::string_view group, std::initializer_list<std::string_view> skip = {}) {
  for (const auto* o : registry.group(group)) {
    bool skipped = false;
    for (const auto s : skip) skipped = skipped || o->name == s;
    if (!skipped) add_registry_flag(app, settings, *o);
  }
}

}  // namespace plumb::cli
