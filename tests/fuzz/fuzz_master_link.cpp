// Master link: decode3 and decode_control on one frame built from the input, encode3 against decode3 on any values
// (NaN and infinities included), and a MasterLinkDevice fed arbitrary frames and well-formed
// command pairs from an honest station, while it reads rates and writes force reflection.
//
// Properties: a frame decode3 accepts re-encodes to the same bytes; an encoded frame decodes to
// the values rounded to the LSB and clipped to the 16-bit range (NaN to 0); the device's rate is
// finite and within the frame range, its status is kStale until the first command and kFault
// exactly when no command has been accepted for more than the timeout; while no third party has
// sent a frame of the link's identifiers with a good checksum, the rate read is the honest
// station's last command with a new sequence number; every reflection frame it sends decodes.
#include <cmath>

#include "fuzz_support.hpp"
#include "ntrfc/hal/can/virtual_bus.hpp"
#include "ntrfc/hal/master_link.hpp"

namespace {

using namespace ntrfc::hal;
using namespace ntrfc::hal::master_link;
using ntrfc::fuzz::Input;
using ntrfc::fuzz::same_frame;

// A CONTROL frame decode_control accepts re-encodes to the same bytes and carries only the two
// defined flags.
void check_control(const CanFrame& f) {
  std::uint8_t flags = 0, seq = 0;
  if (!decode_control(f, flags, seq)) return;
  FUZZ_CHECK((flags & ~(kEstopBit | kResetBit)) == 0);
  FUZZ_CHECK_MSG(same_frame(encode_control(f.identifier(), flags, seq), f), "a decoded CONTROL frame re-encodes to the same bytes");
}

void check_decode(const CanFrame& f) {
  check_control(f);
  for (const double lsb : {kRateLsb, kForceLsb}) {
    double v[3] = {0, 0, 0};
    std::uint8_t seq = 0;
    if (!decode3(f, lsb, v, seq)) continue;
    for (double x : v) FUZZ_CHECK(std::isfinite(x) && std::fabs(x) <= 32768 * lsb);
    FUZZ_CHECK_MSG(same_frame(encode3(f.identifier(), v, lsb, seq), f), "a decoded frame re-encodes to the same bytes");
  }
}

/// What encode3 should send for v: the count nearest v / lsb, clipped to int16 (NaN: 0).
void check_encode(Input& in) {
  const std::uint32_t id = in.u32() & CanFrame::kStandardMask;
  const double v[3] = {in.f64(), in.f64(), in.f64()};
  const std::uint8_t seq = in.u8();
  for (const double lsb : {kRateLsb, kForceLsb}) {
    const CanFrame f = encode3(id, v, lsb, seq);
    double got[3];
    std::uint8_t got_seq = 0;
    FUZZ_CHECK(decode3(f, lsb, got, got_seq) && got_seq == seq);
    for (int i = 0; i < 3; ++i) {
      FUZZ_CHECK(std::isfinite(got[i]));
      const double clipped = std::isnan(v[i]) ? 0.0 : std::fmax(-32768 * lsb, std::fmin(32767 * lsb, v[i]));
      FUZZ_CHECK_MSG(std::fabs(got[i] - clipped) <= 0.5 * lsb * (1 + 1e-9), "encoded to the nearest count");
    }
  }
}

using Bus = VirtualCanBus<256, 8, 8>;

void run_device(Input& in) {
  const std::uint32_t base = in.u16() % 0x7FD;
  const std::uint16_t timeout = static_cast<std::uint16_t>(in.u8());
  Bus bus;
  Bus::Endpoint board_ep, station_ep;
  bus.attach(board_ep);
  bus.attach(station_ep);
  MasterLinkDevice<double> dev(board_ep, base, timeout);

  // The commands the honest station sent, as the device should have taken them: valid while no
  // third party sent a frame of the link's that passes its checksum and no frame was dropped.
  bool tainted = false;
  bool model_any = false;
  int model_last_seq = -1;
  double model_rate[6] = {0, 0, 0, 0, 0, 0};
  std::size_t pending = 0;  // frames queued for the device and not yet read
  auto queued = [&](bool sent) {
    if (!sent) return;
    if (++pending > 256) tainted = true;  // the queue drops
  };

  bool any_accepted = false;
  int since = 0;  // reads since the last accepted command
  std::uint32_t commands = 0;
  for (int ops = 0; !in.empty() && ops < 2000; ++ops) {
    switch (in.u8() % 5) {
      case 0: {  // a third party's frame, perhaps one of the link's identifiers
        const CanFrame f = ntrfc::fuzz::frame(in);
        const std::uint32_t id = f.identifier();
        double v[3];
        std::uint8_t seq = 0;
        if (!f.extended() && (id == base || id == base + 1) && decode3(f, kRateLsb, v, seq)) tainted = true;
        queued(station_ep.send(f));
        break;
      }
      case 1: {  // the station: RATE_LIN and RATE_ANG with one sequence number
        double lin[3], ang[3];
        for (auto& x : lin) x = static_cast<std::int16_t>(in.u16()) * kRateLsb;
        for (auto& x : ang) x = static_cast<std::int16_t>(in.u16()) * kRateLsb;
        const std::uint8_t seq = in.u8();
        queued(station_ep.send(encode3(base, lin, kRateLsb, seq)));
        queued(station_ep.send(encode3(base + 1, ang, kRateLsb, seq)));
        if (!model_any || seq != model_last_seq) {
          model_any = true;
          model_last_seq = seq;
          for (int i = 0; i < 3; ++i) {
            model_rate[i] = lin[i];
            model_rate[3 + i] = ang[i];
          }
        }
        break;
      }
      case 2:
      case 3: {  // one tick
        ntrfc::Cartesian<double, 6> x = ntrfc::Cartesian<double, 6>::Constant(-9);
        const DeviceStatus st = dev.read_rate(x);
        pending -= pending < 64 ? pending : 64;
        for (int i = 0; i < 6; ++i) FUZZ_CHECK(std::isfinite(x(i)) && std::fabs(x(i)) <= 32768 * kRateLsb);
        FUZZ_CHECK(dev.commands() >= commands);
        if (dev.commands() > commands) {
          any_accepted = true;
          since = 0;
        }
        commands = dev.commands();
        ++since;
        if (!any_accepted) FUZZ_CHECK(st == DeviceStatus::kStale);
        else FUZZ_CHECK((st == DeviceStatus::kFault) == (since > timeout));
        if (!tainted && pending == 0) {
          FUZZ_CHECK(any_accepted == model_any);
          for (int i = 0; i < 6; ++i) FUZZ_CHECK_MSG(x(i) == model_rate[i], "the station's last new command is the rate read");
        }
        break;
      }
      case 4: {  // force reflection, any values
        ntrfc::Cartesian<double, 6> F;
        for (int i = 0; i < 6; ++i) F(i) = in.f64();
        dev.write_reflection(F);
        for (CanFrame g; station_ep.receive(g);) {
          double v[3];
          std::uint8_t seq = 0;
          FUZZ_CHECK(g.identifier() == base + 2 && decode3(g, kForceLsb, v, seq));
        }
        break;
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Input in(data, size);
  check_decode(ntrfc::fuzz::frame(in));
  check_encode(in);
  run_device(in);
  return 0;
}
