#pragma once
/// @file
/// JSON writing shared by the formats and the tool: numbers at full precision (the shortest
/// text that reads back to the same double), strings escaped, objects member by member at an
/// indent.

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace plumb::formats::json {

/// The shortest text that reads back to the same double; `null` when not finite.
std::string num(double v);
/// `s` as a JSON string, quoted and escaped.
std::string str(std::string_view s);
/// `[x, y, z]`.
std::string vec(const Eigen::Vector3d& v);
/// `[[row 0], [row 1], [row 2]]`.
std::string mat(const Eigen::Matrix3d& m);

/// An object written member by member, at a given indent.
class Object {
 public:
  explicit Object(int indent) : indent_(indent) {}
  Object& add(const std::string& key, const std::string& json_value);
  [[nodiscard]] std::string text() const;

 private:
  int indent_;
  std::vector<std::string> members_;
};

/// A JSON text nested at `indent` more spaces (every line after the first moved right).
std::string indented(const std::string& text, int indent);

/// An array of strings on one line.
std::string strings(const std::vector<std::string>& items);

}  // namespace plumb::formats::json
