#pragma once
// Keyword options from the option registry (plumb/options/option_registry.hpp): a keyword is
// a registry option's name with '_' for '-' (or one of its other names), its default read
// from a default-constructed settings struct, its docstring line the registry's help. No
// option is declared here; only what Python adds (a Calibration object where the CLI takes a
// file) is handled by the functions that take it.

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "plumb/core/error.hpp"
#include "plumb/options/option_registry.hpp"

namespace plumb::python {

/// What a keyword of kind `k` takes, for error messages.
std::string expected_of(options::Kind k);

/// A registry value as a Python object (unset: None; integers as int).
py::object to_python(const options::Value& v, options::Kind k);

/// The registry's value for the Python object `v` given as keyword `key` for `o` (None:
/// unset): InputError naming the keyword when it is of the wrong kind, not a choice, or fails
/// the option's check.
template <typename S>
options::Value value_of(const options::Option<S>& o, const std::string& key, const py::handle& v) {
  using options::Kind;
  if (v.is_none()) return std::monostate{};
  auto wrong = [&] {
    return InputError(fmt::format("{}: expected {}, not {}", key, expected_of(o.kind),
                                  py::repr(v).cast<std::string>()));
  };
  try {
    switch (o.kind) {
      case Kind::kFlag:
        return v.cast<bool>();
      case Kind::kNumber:
      case Kind::kInteger: {
        if (py::isinstance<py::str>(v) || py::isinstance<py::bool_>(v)) throw wrong();
        const double d = v.cast<double>();
        if (o.kind == Kind::kInteger && d != std::floor(d)) throw wrong();
        if (const auto why = options::check_message(o.check, o.lo, o.hi, d); !why.empty())
          throw InputError(fmt::format("{}: {}", key, why));
        return d;
      }
      case Kind::kPath:
        return fspath(v);
      case Kind::kText:
      case Kind::kUnits:
      case Kind::kChoice: {
        if (!py::isinstance<py::str>(v)) throw wrong();
        const std::string s = v.cast<std::string>();
        if (o.kind != Kind::kChoice) return s;
        const std::string c = options::resolve_choice(o, s);
        if (c.empty())
          throw InputError(
              fmt::format("{}: expected one of {}, not '{}'", key, fmt::join(o.choices, ", "), s));
        return c;
      }
    }
  } catch (const py::cast_error&) {
    throw wrong();
  }
  return std::monostate{};
}

/// Sets the option of `registry` called `key` from `v`; false when `registry` has none.
template <typename S>
bool apply_keyword(const options::Registry<S>& registry, S& settings, const std::string& key,
                   const py::handle& v) {
  const auto* o = registry.find(key);
  if (!o) return false;
  const options::Value value = value_of(*o, key, v);
  try {
    o->set(settings, value);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}{}", key, e.what(),
                                 std::holds_alternative<std::string>(value)
                                     ? fmt::format(", not '{}'", std::get<std::string>(value))
                                     : std::string()));
  }
  return true;
}

/// The TypeError Python raises for a keyword a function does not take.
[[noreturn]] void unknown_keyword(const char* function, const std::string& key);

/// [{name, default, doc, kind, unit, choices, aliases, other_names, cli}] of `registry`, for
/// the docstrings, signatures and stubs plumb/__init__.py and the tests read.
template <typename S>
py::list describe(const options::Registry<S>& registry) {
  const S defaults{};
  py::list out;
  for (const auto& o : registry.options) {
    py::dict d;
    d["name"] = options::python_name(o.name);
    d["default"] = to_python(o.get(defaults), o.kind);
    d["doc"] = o.help;
    d["kind"] = std::string(options::to_string(o.kind));
    d["unit"] = o.unit;
    d["choices"] = o.choices;
    py::dict aliases;
    for (const auto& [a, c] : o.aliases) aliases[py::str(a)] = c;
    d["aliases"] = aliases;
    py::list other;
    for (const auto& n : o.other_names) other.append(options::python_name(n));
    d["other_names"] = other;
    d["cli"] =
        (o.short_name ? std::string("-") + o.short_name + "," : std::string()) + "--" + o.name;
    d["group"] = o.group;
    out.append(d);
  }
  return out;
}

// ---- plan's keywords: plumb plan's options are not in the registry yet ----

template <typename Opts>
struct Option {
  std::string name;
  std::string doc;  ///< what it is, with units or choices
  std::function<py::object(const Opts&)> get;
  std::function<void(Opts&, const py::handle&)> set;
};

/// [(name, default, doc)] for the docstrings plumb/__init__.py writes at import.
template <typename Opts>
py::list describe(const std::vector<Option<Opts>>& options) {
  const Opts defaults{};
  py::list out;
  for (const auto& o : options) {
    py::dict d;
    d["name"] = o.name;
    d["default"] = o.get(defaults);
    d["doc"] = o.doc;
    out.append(d);
  }
  return out;
}

/// `defaults` with every keyword of `kwargs` applied; an unknown keyword is a TypeError (as
/// Python's own), a value of the wrong kind an InputError naming the keyword.
template <typename Opts>
Opts apply_kwargs(const std::vector<Option<Opts>>& options, const py::dict& kwargs,
                  const char* function, Opts opts = {}) {
  for (const auto& item : kwargs) {
    const py::handle value = item.second;
    const std::string k = py::str(item.first).cast<std::string>();
    const Option<Opts>* found = nullptr;
    for (const auto& o : options)
      if (o.name == k) found = &o;
    if (!found) unknown_keyword(function, k);
    try {
      found->set(opts, value);
    } catch (const py::cast_error&) {
      throw InputError(fmt::format("{}: expected {}, not {}", k, found->doc,
                                   py::repr(value).cast<std::string>()));
    }
  }
  return opts;
}

/// A string keyword among `choices` (InputError listing them otherwise).
inline std::string choice(const py::handle& v, const std::string& name,
                          const std::vector<std::string>& choices) {
  const std::string s = py::str(v).cast<std::string>();
  for (const auto& c : choices)
    if (c == s) return s;
  throw InputError(
      fmt::format("{}: expected one of {}, not '{}'", name, fmt::join(choices, ", "), s));
}

}  // namespace plumb::python
