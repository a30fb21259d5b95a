#pragma once
/// @file
/// Decimal text of a double as `printf("%.9g")` and `std::to_chars(..., general, 9)` write it,
/// byte for byte, several times faster than either on the corrected log's hot path.

namespace plumb::io {

/// Room `write_g9` may use.
inline constexpr int kG9Chars = 32;

/// Writes `v` at 9 significant digits in the `%g` style (trailing zeros dropped) to `out`,
/// which has kG9Chars bytes of room; returns the end of what was written.
char* write_g9(char* out, double v);

}  // namespace plumb::io
