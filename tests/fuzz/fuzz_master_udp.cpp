// The master link over UDP: the COMMAND and REFLECT decoders on the input's bytes under a key,
// and a MasterLinkUdpDevice on an in-process datagram pipe whose far end the input drives with
// the honest station's commands (any sequence, counts and flags, encoded under the key), those
// commands replayed or changed in flight, datagrams under another key, and arbitrary bytes.
//
// Properties: nothing the input writes itself decodes (it cannot know the tag), unless it is
// byte for byte a datagram the harness encoded; a decoded datagram re-encodes to the same bytes;
// every datagram the device receives is exactly one of taken, replayed, forged or malformed; the
// rate read is always the newest-sequence honest command's (never a changed or foreign one's);
// the emergency stop follows that command's flag.
#include <array>
#include <cstring>
#include <set>
#include <vector>

#include "fuzz_support.hpp"
#include "ntrfc/hal/master_link_udp.hpp"
#include "ntrfc/hal/net/datagram_pipe.hpp"

namespace {

using namespace ntrfc::hal;
using namespace ntrfc::hal::master_udp;
using ntrfc::fuzz::Input;

Key key_of(std::uint8_t base) {
  Key k;
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(base + 13 * i);
  return k;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Key key = key_of(7), other = key_of(99);
  {  // The decoders on the raw input: only an encoding of ours could pass; none exists here.
    Command c;
    Reflection r;
    FUZZ_CHECK(decode(key, data, size, c) != Verdict::kOk || std::memcmp(encode(key, c).data(), data, size) == 0);
    FUZZ_CHECK(decode(key, data, size, r) != Verdict::kOk || std::memcmp(encode(key, r).data(), data, size) == 0);
  }
  Input in(data, size);
  DatagramPipe<64, 32> pipe;
  MasterLinkUdpDevice<double> dev(pipe.a(), key, 20, 5, 1e-4);
  std::vector<std::array<std::uint8_t, kCommandBytes>> honest;  // everything the station sent
  bool any = false;
  std::uint64_t newest = 0;
  Command best;
  std::uint64_t delivered = 0;
  auto deliver = [&](const std::uint8_t* p, std::size_t n) {
    if (pipe.b().send(p, n)) ++delivered;
  };
  for (int op = 0; op < 256 && !in.empty(); ++op) {
    const std::uint8_t kind = in.u8() % 6;
    if (kind == 0) {  // an honest command
      Command c;
      c.seq = in.u8() < 200 ? newest + 1 + in.u8() : in.u64();
      for (auto& v : c.counts) v = static_cast<std::int16_t>(in.u16());
      c.flags = in.u8() & 0x03;
      const auto b = encode(key, c);
      honest.push_back(b);
      if (pipe.b().send(b.data(), b.size())) {
        ++delivered;
        if (!any || c.seq > newest) {
          any = true;
          newest = c.seq;
          best = c;
        }
      }
    } else if (kind == 1 && !honest.empty()) {  // a replay of an earlier one
      const auto& b = honest[in.u16() % honest.size()];
      Command c;
      FUZZ_CHECK(decode(key, b.data(), b.size(), c) == Verdict::kOk);
      if (pipe.b().send(b.data(), b.size())) {
        ++delivered;
        if (!any || c.seq > newest) {  // a held-back one that is still the newest counts: it is authentic
          any = true;
          newest = c.seq;
          best = c;
        }
      }
    } else if (kind == 2 && !honest.empty()) {  // changed in flight: one byte
      auto b = honest[in.u16() % honest.size()];
      const std::size_t i = in.u8() % b.size();
      const std::uint8_t x = static_cast<std::uint8_t>(in.u8() | 1);
      b[i] = static_cast<std::uint8_t>(b[i] ^ x);
      Command c;
      FUZZ_CHECK(decode(key, b.data(), b.size(), c) != Verdict::kOk);
      deliver(b.data(), b.size());
    } else if (kind == 3) {  // under another key
      Command c;
      c.seq = in.u64();
      const auto b = encode(other, c);
      deliver(b.data(), b.size());
    } else if (kind == 4) {  // arbitrary bytes
      std::array<std::uint8_t, 60> b{};
      const std::size_t n = in.u8() % b.size();
      for (std::size_t i = 0; i < n; ++i) b[i] = in.u8();
      deliver(b.data(), n);
    } else {
      ntrfc::Cartesian<double, 6> x = ntrfc::Cartesian<double, 6>::Constant(7);
      const DeviceStatus st = dev.read_rate(x);
      FUZZ_CHECK(dev.commands() + dev.replayed() + dev.forged() + dev.malformed() == delivered);
      if (!any) {
        FUZZ_CHECK(st == DeviceStatus::kStale);
        FUZZ_CHECK(dev.estop());
        continue;
      }
      for (int i = 0; i < 6; ++i) FUZZ_CHECK(x(i) == best.counts[static_cast<std::size_t>(i)] * 1e-4);
      if ((best.flags & master_link::kEstopBit) != 0) FUZZ_CHECK(dev.estop());
      std::uint8_t drain[64];
      for (int k = 0; k < 40 && pipe.b().receive(drain, sizeof drain) >= 0; ++k) {
      }
    }
  }
  return 0;
}
