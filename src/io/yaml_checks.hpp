#pragma once
// Checks on a parsed YAML document that yaml-cpp leaves to its user (private to the library).

#include <yaml-cpp/yaml.h>

#include <string>

namespace plumb::io::detail {

/// Throws InputError when a mapping anywhere in `root` has a key twice: yaml-cpp keeps both
/// and `node[key]` reads the first, so `output_units: m/s^2` then `output_units: g` would
/// silently mean m/s². The message names both lines.
void refuse_duplicate_keys(const YAML::Node& root, const std::string& source);

/// Throws InputError naming the line when `text` has an anchor or an alias: a few hundred
/// bytes of nested aliases expand to billions of nodes for anything that walks the document,
/// and no file plumb reads needs them (its writers never write one). Reads the text's events
/// only, before any document is built.
void refuse_aliases(const std::string& text, const std::string& source);

}  // namespace plumb::io::detail
