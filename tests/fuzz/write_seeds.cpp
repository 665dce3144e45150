// Writes the binary seed inputs of the fuzz corpora (tests/fuzz/corpus): the golden frames of the
// unit tests, laid out as each harness reads its input and followed by a script that brings the
// devices up and through their faults, and small captures written by PcapWriter. The text seeds
// (candump lines, TOML files) are committed as they are.
//   cmake --build --preset fuzz --target fuzz_write_seeds
//   build/fuzz/tests/fuzz/fuzz_write_seeds tests/fuzz/corpus
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ntrfc/hal/ati/netcan_oem.hpp"
#include "ntrfc/hal/can/log.hpp"
#include "ntrfc/hal/canopen/cia301.hpp"
#include "ntrfc/hal/master_link.hpp"

namespace {

using namespace ntrfc::hal;

/// The inverse of fuzz_support.hpp's Input and frame().
struct Seed {
  std::vector<std::uint8_t> b;
  Seed& u8(unsigned v) { b.push_back(static_cast<std::uint8_t>(v)); return *this; }
  Seed& u16(unsigned v) { return u8(v & 0xFF).u8(v >> 8); }
  Seed& u32(std::uint32_t v) { return u16(v & 0xFFFF).u16(v >> 16); }
  Seed& f64(double d) {
    std::uint64_t u;
    std::memcpy(&u, &d, sizeof u);
    return u32(static_cast<std::uint32_t>(u)).u32(static_cast<std::uint32_t>(u >> 32));
  }
  Seed& frame(const CanFrame& f) {
    u8((f.extended() ? 1 : 0) | (f.rtr() ? 2 : 0) | (f.error() ? 4 : 0)).u32(f.id).u8(f.len);
    for (int i = 0; i < 8; ++i) u8(f.data[static_cast<size_t>(i)]);
    return *this;
  }
  Seed& append(const Seed& s) {
    b.insert(b.end(), s.b.begin(), s.b.end());
    return *this;
  }
};

CanFrame golden(const std::string& text) {
  CanFrame f;
  std::string iface, err;
  if (!parse_candump("(0.0) can0 " + text, f, iface, err)) std::fprintf(stderr, "%s: %s\n", text.c_str(), err.c_str());
  return f;
}

bool write(const std::string& path, const Seed& s) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  const bool ok = f && std::fwrite(s.b.data(), 1, s.b.size(), f) == s.b.size();
  if (f) std::fclose(f);
  if (!ok) std::fprintf(stderr, "write_seeds: cannot write %s\n", path.c_str());
  return ok;
}

// fuzz_canopen: frame, builder values, the master's configuration, then operations.
Seed canopen_script() {
  Seed s;
  s.u8(2).u16(0x0027).u16(0x6041).u32(123456).u8(1).u8(4);          // builders
  s.u8(0).u8(1).f64(8192000.0).u32(1000).u32(0).u8(49).u8(149).u8(98);  // nodes 1, 2; hb 50 / 200; SDO 100
  auto ticks = [&](int n) { s.u8(7).u8(n - 1); };
  ticks(256);                                      // bring-up: configured
  s.u8(8);                                         // enable
  ticks(20);
  s.u8(12).f64(0.001).f64(-0.002);                 // targets
  s.u8(6).u8(6).u8(6);
  s.u8(9);                                         // quick stop
  ticks(10);
  s.u8(8);
  ticks(20);
  s.u8(15).u8(1).u8(0).u16(0x2310).u8(0);          // drive 2: over-current
  ticks(10);
  s.u8(11);                                        // fault reset
  ticks(30);
  s.u8(8);
  ticks(20);
  s.u8(0).frame(cia301::heartbeat(1, cia301::NmtState::kBootUp));
  s.u8(0).frame(golden("081#0000000000000000"));  // EMCY "no error"
  ticks(5);
  s.u8(10);                                        // disable
  ticks(5);
  s.u8(15).u8(0).u8(2).u8(1);                      // drive 1 falls silent
  ticks(256);
  s.u8(13).u8(1);                                  // shutdown
  ticks(5);
  s.u8(13).u8(0);                                  // start again
  ticks(100);
  return s;
}

// fuzz_ati: base id, frame, builder values, an assembler stream, the board, then operations.
Seed ati_seed(const CanFrame& f) {
  Seed s;
  s.u8(0x0A).frame(f);
  for (float v : {1.0f, 2.0f, -1.0f, 0.5f, 0.0f, -2.0f}) {
    std::uint32_t u;
    std::memcpy(&u, &v, sizeof u);
    s.u32(u);
  }
  s.u16(0x8001).u16(0x0102).u16(0xFFFE).u16(0x0304).u16(0x7FFF).u16(0x8000).u16(0x0506).u32(1000000).u32(1000);
  s.u8(3).frame(golden("0A1#FFFE7FFF0506")).frame(golden("0A0#8001010203048000")).frame(golden("0A1#FFFE7FFF0506"));
  for (int r = 0; r < 6; ++r)
    for (int k = 0; k < 6; ++k) s.u8(r == k ? 99 : (r + k) % 5);
  s.u32(1000000 - 1).u32(1000 - 1).u8(99).u8(2);  // counts, reader timeout 100 ticks, stale after 2
  auto ticks = [&](int n) {
    for (int i = 0; i < n; ++i) s.u8(3);
  };
  ticks(24);                                       // the calibration read
  s.u8(7).u16(10).u16(0xFFF6).u16(3).u16(0).u16(1).u16(0);  // a wrench on the board
  ticks(4);
  s.u8(6);                                         // tare
  ticks(4);
  s.u8(7).u16(20).u16(0).u16(0).u16(0).u16(0).u16(2);
  ticks(4);
  s.u8(5);                                         // read the calibration again
  ticks(24);
  s.u8(0).frame(golden("0A7#0000000000000000"));  // counts of zero from a third party
  ticks(6);
  return s;
}

// fuzz_master_link: frame, values to encode, the device, then operations.
Seed master_link_seed(const CanFrame& f) {
  Seed s;
  s.frame(f).u32(0x302).f64(1.5).f64(-0.25).f64(400.0).u8(9);
  s.u16(0x300).u8(20);
  auto pair = [&](int vx, int wz, int seq) { s.u8(1).u16(vx & 0xFFFF).u16(0).u16(0).u16(0).u16(0).u16(wz & 0xFFFF).u8(seq); };
  pair(1000, -200, 1);
  s.u8(2);
  pair(-2000, 0, 2);
  s.u8(2).u8(2);
  pair(5, 5, 2);  // a repeated sequence number: not a new command
  s.u8(2);
  for (int i = 0; i < 25; ++i) s.u8(2);  // silence: a lost link
  pair(7, 7, 3);
  s.u8(2);
  s.u8(4).f64(12.5).f64(-3.0).f64(0.01).f64(0).f64(0).f64(0);  // force reflection
  CanFrame bad = f;
  bad.data[2] ^= 1;
  s.u8(0).frame(bad);
  s.u8(2);
  return s;
}

bool write_pcap(const std::string& path, const std::vector<CanFrame>& frames) {
  PcapWriter w;
  const std::string err = w.open(path);
  if (!err.empty()) {
    std::fprintf(stderr, "write_seeds: %s\n", err.c_str());
    return false;
  }
  bool ok = true;
  for (const CanFrame& f : frames) ok = w.write(f) && ok;
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_write_seeds CORPUS_DIR (tests/fuzz/corpus)\n");
    return 2;
  }
  const std::string dir = argv[1];
  bool ok = true;

  // The golden frames of tests/hal/test_cia301.cpp, one seed each, each with the script.
  const char* cia301[] = {"183#271610270000", "181#3706F0D8FFFF", "582#6060600000000000", "582#8060600011000906",
                          "582#4B41600027060000", "582#4F61600008000000", "582#4364600040E20100", "705#7F",
                          "70A#00", "085#1023010000000000", "000#8202", "080#"};
  int k = 0;
  for (const char* g : cia301) {
    Seed s;
    s.frame(golden(g)).append(canopen_script());
    ok = write(dir + "/canopen/golden-" + std::to_string(k++), s) && ok;
  }

  // tests/hal/test_ati.cpp.
  const char* ati[] = {"0A0#8001010203048000", "0A1#FFFE7FFF0506", "0A2#3F80000040000000", "0A3#BF8000003F000000",
                       "0A4#00000000C0000000", "0A7#000F4240000003E8", "0A2#03"};
  k = 0;
  for (const char* g : ati) ok = write(dir + "/ati/golden-" + std::to_string(k++), ati_seed(golden(g))) && ok;

  // tests/hal/test_master_link.cpp's rate frame, and a reflection frame.
  const double v[3] = {0.1, -0.2, 0.0015};
  ok = write(dir + "/master_link/golden-0", master_link_seed(master_link::encode3(0x300, v, master_link::kRateLsb, 7))) && ok;
  const double F[3] = {12.5, -3.0, 0.01};
  ok = write(dir + "/master_link/golden-1", master_link_seed(master_link::encode3(0x302, F, master_link::kForceLsb, 200))) && ok;

  // Captures: tests/hal/test_can.cpp's two frames, a header alone, a bring-up's first frames.
  CanFrame a = golden("601#2F60600008000000"), b = golden("001ABCDE#11");
  a.timestamp_ns = 1'000'000'250'000ull;
  b.timestamp_ns = 1'000'001'000'000ull;
  ok = write_pcap(dir + "/pcap/golden.pcap", {a, b}) && ok;
  ok = write_pcap(dir + "/pcap/empty.pcap", {}) && ok;
  std::vector<CanFrame> bringup = {cia301::nmt(cia301::NmtCommand::kResetCommunication, 0),
                                   cia301::heartbeat(1, cia301::NmtState::kBootUp),
                                   cia301::sdo_download(1, 0x1017, 0, 50, 2), golden("581#6017100000000000"),
                                   cia301::sync_frame(), golden("20000080#0000000000000000"), golden("701#R")};
  for (std::size_t i = 0; i < bringup.size(); ++i) bringup[i].timestamp_ns = 1'700'000'000'000'000'000ull + i * 1'000'000ull;
  ok = write_pcap(dir + "/pcap/bringup.pcap", bringup) && ok;
  return ok ? 0 : 1;
}
