// pcap captures: read_pcap on the input as a file, and PcapWriter on frames built from the input,
// read back.
//
// Properties: the reader either returns frames of 0..8 bytes or a one-line error that begins
// with the path; what it read, written again with PcapWriter, reads back as the same frames
// (identifier and flags, length, data; the time to the microsecond, where the writer's 32-bit
// seconds hold it); any frames the writer writes read back unchanged.
#include <vector>

#include "fuzz_support.hpp"
#include "ntrfc/hal/can/log.hpp"

namespace {

using namespace ntrfc::hal;
using ntrfc::fuzz::Input;
using ntrfc::fuzz::same_frame;

constexpr std::uint64_t kWriterSeconds = 1ull << 32;  // PcapWriter's seconds field is 32 bits

void write_and_read_back(const std::vector<CanFrame>& frames, const std::string& path) {
  {
    PcapWriter w;
    FUZZ_CHECK(w.open(path).empty());
    for (const CanFrame& f : frames) FUZZ_CHECK(w.write(f));
  }
  std::vector<CanFrame> back;
  std::string error;
  FUZZ_CHECK_MSG(read_pcap(path, back, error), error);
  FUZZ_CHECK(back.size() == frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    FUZZ_CHECK(same_frame(back[i], frames[i]));
    const std::uint64_t t = frames[i].timestamp_ns;
    if (t / 1000000000ull < kWriterSeconds) FUZZ_CHECK(back[i].timestamp_ns == t - t % 1000);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = ntrfc::fuzz::scratch_path(".pcap");
  ntrfc::fuzz::write_file(path, data, size);
  std::vector<CanFrame> frames;
  std::string error;
  if (read_pcap(path, frames, error)) {
    for (const CanFrame& f : frames) FUZZ_CHECK(f.len <= 8);
    write_and_read_back(frames, path);
  } else {
    FUZZ_CHECK_MSG(ntrfc::fuzz::one_line_from(error, path + ": "), error);
  }

  Input in(data, size);
  std::vector<CanFrame> built;
  for (int n = in.u8() % 8; n > 0; --n) {
    CanFrame f = ntrfc::fuzz::frame(in);
    f.timestamp_ns = in.u64();
    built.push_back(f);
  }
  write_and_read_back(built, path);
  return 0;
}
