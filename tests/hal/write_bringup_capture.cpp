// Writes a CANopen bring-up of one CiA 402 drive (node 2) as the board's master will sequence
// it, through the project's frame builders and pcap writer, for tshark to decode
// (tests/hal/tshark_decode.sh). Usage: write_bringup_capture FILE.pcap
#include <cstdio>

#include "ntrfc/hal/can/log.hpp"
#include "ntrfc/hal/canopen/cia301.hpp"
#include "ntrfc/hal/canopen/cia402.hpp"

using namespace ntrfc::hal;
using namespace ntrfc::hal::cia301;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_bringup_capture FILE.pcap\n");
    return 2;
  }
  PcapWriter w;
  const std::string err = w.open(argv[1]);
  if (!err.empty()) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  std::uint64_t t_ns = 1'000'000'000ull;
  auto put = [&](CanFrame f) {
    f.timestamp_ns = t_ns;
    t_ns += 1'000'000ull;
    return w.write(f);
  };
  auto reply = [](std::uint8_t node, std::uint8_t cmd, std::uint16_t index, std::uint8_t sub) {
    CanFrame f;
    f.id = kSdoTxBase + node;
    f.len = 8;
    f.data = {cmd, static_cast<std::uint8_t>(index), static_cast<std::uint8_t>(index >> 8), sub, 0, 0, 0, 0};
    return f;
  };
  const std::uint8_t node = 2;
  bool ok = put(nmt(NmtCommand::kResetCommunication, node)) && put(heartbeat(node, NmtState::kBootUp)) &&
            put(sdo_download(node, 0x6060, 0, 8, 1)) && put(reply(node, 0x60, 0x6060, 0)) &&  // CSP
            put(sdo_download(node, 0x60C2, 1, 1, 1)) && put(reply(node, 0x60, 0x60C2, 1)) &&  // 1 ms
            put(nmt(NmtCommand::kStart, node)) && put(heartbeat(node, NmtState::kOperational));
  std::uint16_t cw = 0;
  cia402::State s = cia402::State::kSwitchOnDisabled;
  for (int k = 0; k < 3 && ok; ++k) {  // Shutdown, Switch on, Enable operation, one SYNC each
    cw = cia402::next_command_to_enable(s, cw);
    s = cia402::drive_transition(s, cw, 0, false);
    CanFrame tpdo;
    tpdo.id = kTpdo1Base + node;
    tpdo.len = 6;
    tpdo.data[0] = static_cast<std::uint8_t>(cia402::statusword_of(s));
    ok = put(sync_frame()) && put(rpdo1_csp(node, cw, 0)) && put(tpdo);
  }
  return ok && s == cia402::State::kOperationEnabled ? 0 : 1;
}
