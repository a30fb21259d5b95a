#pragma once
/// @file
/// The live page's static files (web/live/ in the source tree), built into the library by
/// CMake (cmake/EmbedFiles.cmake), so the tool serves them with nothing installed beside it.

#include <string_view>

namespace plumb::view {

struct PageFile {
  std::string_view name;          ///< "index.html", "live.js", "live.css"
  std::string_view content_type;  ///< "text/html; charset=utf-8", ...
  std::string_view bytes;
};

/// The file called `name`, or nullptr.
const PageFile* page_file(std::string_view name);

}  // namespace plumb::view
