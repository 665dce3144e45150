// The time a classical CAN frame holds the bus, at its worst: for an 11-bit identifier and n data
// bytes, 34 + 8n + 13 + floor((34 + 8n - 1) / 4) bit times, the stuff bits at their most and the
// interframe space included (Davis, Burns, Bril and Lukkien, "Controller Area Network (CAN)
// schedulability analysis: refuted, revisited and revised", Real-Time Systems 35, 2007, eq. 2 with
// g = 34): 55 bits at n = 0, 115 at n = 6, 135 at n = 8. The board config's bus-load check sums
// these over a control period (config/bus_load.hpp).
#pragma once

namespace ntrfc::hal {

constexpr int worst_case_frame_bits(int data_bytes) { return 34 + 8 * data_bytes + 13 + (34 + 8 * data_bytes - 1) / 4; }

static_assert(worst_case_frame_bits(0) == 55 && worst_case_frame_bits(6) == 115 && worst_case_frame_bits(8) == 135,
              "Davis et al. 2007: 55, 115 and 135 bits");

}  // namespace ntrfc::hal
