// Output helpers of the host programs: files written whole or not at all, JSON numbers.
#pragma once

#include <string>

namespace ntrfc::sim {

/// Writes `content` to `path` through a temporary file in the same directory and a rename, so
/// a reader never sees a half-written file. Creates the parent directory. "" or the reason.
std::string write_file_atomic(const std::string& path, const std::string& content);

/// A JSON number, or null for NaN/Inf.
std::string json_number(double v);

}  // namespace ntrfc::sim
