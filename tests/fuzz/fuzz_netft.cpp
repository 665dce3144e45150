// ATI Net F/T RDT over UDP: the request and record decoders on the input's bytes, and two
// NetFtSensors (double and float) on an in-process datagram pipe whose far end the input drives:
// arbitrary datagrams, records built from the input (any sequence, status, counts), ticks.
//
// Properties: a decoded request or record re-encodes to the same bytes, and only 8-byte requests
// with the header and a known command and only 36-byte records decode; every datagram the sensor
// receives is exactly one of taken, late or malformed; the wrench is finite and is the newest
// taken record's counts over the counts per unit; a late record never changes it; kFault exactly
// when that record's status is not zero; kStale before any record; lost records are the gaps of
// the taken sequence.
#include <array>
#include <cmath>
#include <cstring>

#include "fuzz_support.hpp"
#include "ntrfc/hal/ati/netft_rdt.hpp"
#include "ntrfc/hal/ati/netft_sensor.hpp"
#include "ntrfc/hal/net/datagram_pipe.hpp"

namespace {

using namespace ntrfc::hal;
using ntrfc::fuzz::Input;

void check_decoders(const std::uint8_t* p, std::size_t n) {
  netft::Request q;
  if (netft::decode(p, n, q)) {
    FUZZ_CHECK(n == netft::kRequestBytes);
    const auto b = netft::encode(q);
    FUZZ_CHECK(std::memcmp(b.data(), p, n) == 0);
  }
  netft::Record r;
  if (netft::decode(p, n, r)) {
    FUZZ_CHECK(n == netft::kRecordBytes);
    const auto b = netft::encode(r);
    FUZZ_CHECK(std::memcmp(b.data(), p, n) == 0);
  }
}

template <class S>
struct Side {
  DatagramPipe<64, 32> pipe;
  NetFtSensor<S> sensor{pipe.a(), 1000000.0, 1000000.0, 2};
  netft::SequenceTracker mirror;  // what the sensor should have taken
  netft::Record newest{};
  bool have = false;
  std::uint64_t delivered = 0;

  void deliver(const std::uint8_t* p, std::size_t n) {
    if (!pipe.b().send(p, n)) return;
    ++delivered;
    netft::Record r;
    if (netft::decode(p, n, r) && mirror.take(r.rdt_sequence) != netft::Arrival::kLate) {
      newest = r;
      have = true;
    }
  }

  void tick() {
    ntrfc::Cartesian<S, 6> F = ntrfc::Cartesian<S, 6>::Constant(S(7));
    const DeviceStatus st = sensor.read_wrench(F);
    FUZZ_CHECK(sensor.records() + sensor.late() + sensor.malformed() == delivered);
    FUZZ_CHECK(sensor.lost() == mirror.lost());
    if (!have) {
      FUZZ_CHECK(st == DeviceStatus::kStale);
      return;
    }
    FUZZ_CHECK(F.allFinite());
    for (int i = 0; i < 6; ++i)
      FUZZ_CHECK(F(i) == static_cast<S>(static_cast<double>(newest.counts[static_cast<std::size_t>(i)]) / 1000000.0));
    FUZZ_CHECK((st == DeviceStatus::kFault) == (newest.status != 0));
    // Drain what the sensor sent (its requests) so the pipe never fills.
    std::uint8_t b[16];
    for (int k = 0; k < 40 && pipe.b().receive(b, sizeof b) >= 0; ++k) {
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check_decoders(data, size);
  Input in(data, size);
  Side<double> d;
  Side<float> f;
  FUZZ_CHECK(d.sensor.activate() == Result::kOk);
  FUZZ_CHECK(f.sensor.activate() == Result::kOk);
  for (int op = 0; op < 512 && !in.empty(); ++op) {
    const std::uint8_t kind = in.u8() % 4;
    if (kind == 0) {  // a record from the input
      netft::Record r;
      r.rdt_sequence = in.u32();
      r.ft_sequence = in.u32();
      r.status = in.u8() < 16 ? in.u32() : 0;
      for (auto& c : r.counts) c = static_cast<std::int32_t>(in.u32());
      const auto b = netft::encode(r);
      d.deliver(b.data(), b.size());
      f.deliver(b.data(), b.size());
    } else if (kind == 1) {  // arbitrary bytes
      std::array<std::uint8_t, 48> b{};
      const std::size_t n = in.u8() % b.size();
      for (std::size_t i = 0; i < n; ++i) b[i] = in.u8();
      check_decoders(b.data(), n);
      d.deliver(b.data(), n);
      f.deliver(b.data(), n);
    } else {
      d.tick();
      f.tick();
    }
  }
  d.tick();
  f.tick();
  return 0;
}
