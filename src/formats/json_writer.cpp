#include "plumb/formats/json_writer.hpp"

#include <fmt/format.h>

#include <cmath>

namespace plumb::formats::json {

// The shortest text that reads back to the same double (full precision, no noise digits).
std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  return fmt::format("{}", v);
}

std::string str(std::string_view s) {
  std::string o = "\"";
  for (const char ch : s) {
    switch (ch) {
      case '"':
        o += "\\\"";
        break;
      case '\\':
        o += "\\\\";
        break;
      case '\n':
        o += "\\n";
        break;
      case '\r':
        o += "\\r";
        break;
      case '\t':
        o += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20)
          o += fmt::format("\\u{:04x}", static_cast<unsigned>(ch));
        else
          o += ch;
    }
  }
  return o + "\"";
}

std::string vec(const Eigen::Vector3d& v) {
  return fmt::format("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]));
}
std::string mat(const Eigen::Matrix3d& m) {
  return fmt::format("[{}, {}, {}]", vec(m.row(0).transpose()), vec(m.row(1).transpose()),
                     vec(m.row(2).transpose()));
}

Object& Object::add(const std::string& key, const std::string& json_value) {
  members_.push_back(fmt::format("{:{}}{}: {}", "", indent_ + 2, str(key), json_value));
  return *this;
}

std::string Object::text() const {
  if (members_.empty()) return "{}";
  std::string o = "{\n";
  for (std::size_t i = 0; i < members_.size(); ++i)
    o += members_[i] + (i + 1 < members_.size() ? ",\n" : "\n");
  return o + fmt::format("{:{}}}}", "", indent_);
}

/// A JSON text nested at `indent` more spaces (every line after the first moved right).
std::string indented(const std::string& text, int indent) {
  std::string o;
  for (const char ch : text) {
    o += ch;
    if (ch == '\n') o.append(static_cast<std::size_t>(indent), ' ');
  }
  return o;
}

/// An array of strings on one line.
std::string strings(const std::vector<std::string>& items) {
  std::string o = "[";
  for (std::size_t i = 0; i < items.size(); ++i) o += (i ? ", " : "") + str(items[i]);
  return o + "]";
}

}  // namespace plumb::formats::json
