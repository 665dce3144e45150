// Output helpers of the host programs: files written whole or not at all, CSV numbers.
#pragma once

#include <string>

namespace ntrfc::sim {

/// Writes `content` to `path` through a temporary file in the same directory and a rename, so
/// a reader never sees a half-written file. Creates the parent directory. "" or the reason.
std::string write_file_atomic(const std::string& path, const std::string& content);

/// A number for a CSV cell (%.9g), or "null" for NaN/Inf (the plots read it as missing).
std::string csv_number(double v);

}  // namespace ntrfc::sim
