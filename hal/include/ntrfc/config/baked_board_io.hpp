// Host side of a baked board config (baked_board.hpp): bake a loaded BoardConfig, and write the
// header an image builds it from. Host code (std::string, streams); ntrfc-bake is its program.
#pragma once

#include <string>

#include "ntrfc/config/baked_board.hpp"
#include "ntrfc/config/board_config.hpp"

namespace ntrfc::config {

/// What cannot be baked, or "": a URDF arm, a board of another joint count, more buses or SDO
/// writes than an image holds, a master link over UDP or a Net F/T sensor (an image has CAN).
std::string check_bakeable(const BoardConfig& c, int joints);

/// The config's numbers (check_bakeable must have returned "").
template <int N>
BakedBoard<N> bake(const BoardConfig& c);

/// The header: a comment naming the source, and `inline BakedBoard<N> FUNCTION()` in
/// ntrfc::baked that returns the config, every field written so that it reads back exactly.
template <int N>
std::string baked_header(const BakedBoard<N>& b, const std::string& source, const std::string& function);

/// A double as C++ source that reads back as the same value (NaN and infinities included).
std::string cpp_literal(double v);

/// The start of a generated header, to `namespace ntrfc::baked {`: the comment naming the source
/// and the bake check, `#pragma once`, then `includes` (lines of #include).
std::string baked_header_opening(const std::string& source, const std::string& includes);

}  // namespace ntrfc::config
