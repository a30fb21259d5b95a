#pragma once
/// @file
/// Small text files read whole (calibrations, noise files, direction lists), with their size
/// limit enforced while reading: a file past the limit, a device that never ends (/dev/zero)
/// or a folder is refused before it can fill memory.

#include <cstddef>
#include <string>
#include <string_view>

namespace plumb::io {

/// The text of `path`, at most `max_bytes` long; `what` names the kind of file in the
/// refusal ("larger than 1048576 bytes: not a plumb calibration file"). Throws InputError
/// when it cannot be opened, is a folder, or is longer than `max_bytes`.
std::string read_text_file(const std::string& path, std::size_t max_bytes, std::string_view what);

/// The limit of a calibration, noise or imu_tk file [bytes]: 1 MiB, a thousand times the
/// largest plumb writes.
inline constexpr std::size_t kMaxSmallFileBytes = 1 << 20;

}  // namespace plumb::io
