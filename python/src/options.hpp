#pragma once
// Keyword options bound to a library options struct: each has a name (the CLI flag's, with
// underscores), its default read from a default-constructed struct (so no default is written
// twice), a one-line description with units, and how a Python value sets the field.

#include <fmt/format.h>

#include <functional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "plumb/core/error.hpp"

namespace plumb::python {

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
  for (const auto& o : options) out.append(py::make_tuple(o.name, o.get(defaults), o.doc));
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
    if (!found)
      throw py::type_error(
          fmt::format("{}() got an unexpected keyword argument '{}'", function, k));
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
