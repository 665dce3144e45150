#include "ntrfc/board/can_board.hpp"

#include <cmath>

namespace ntrfc::board {

template class CanBoard<Controller1P>;
template class CanBoard<ControllerArm>;
template class CanBoard<ControllerArm7>;

}  // namespace ntrfc::board
