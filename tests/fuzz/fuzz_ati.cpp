// ATI Net CAN OEM: opcode_of and the parsers on one frame built from the input, the builders
// against the parsers, an SgAssembler fed a stream of frames, and an AtiCalibrationReader and two
// AtiForceTorqueSensors (double and float) on a bus with an emulated board, while the input
// injects arbitrary frames, ticks, starts and tares.
//
// Properties: a parsed frame re-encodes to the same bytes (floats bit for bit); a built frame
// parses back to its values; a complete strain-gauge reading is exactly the last READ_SG A frame
// and the B frame that completed it; the reader only sends its requests, never reports kDone with
// a calibration that has a zero count or a non-finite element, keeps its result, and reads the
// board's calibration exactly when no other frame of the board's identifiers was injected; the
// sensors report kStale before any reading and kFault exactly when the reading's error bit is set,
// their wrench is finite, and the reading after a tare is zero.
#include <array>
#include <cstring>
#include <memory>

#include "fuzz_support.hpp"
#include "ntrfc/hal/ati/ati_calibration_reader.hpp"
#include "ntrfc/hal/ati/ati_ft_sensor.hpp"
#include "ntrfc/hal/ati/netcan_oem.hpp"
#include "ntrfc/hal/can/virtual_bus.hpp"
#include "ntrfc/sim/ati_ft_emulator.hpp"

namespace {

using namespace ntrfc::hal;
using namespace ntrfc::hal::ati;
using ntrfc::fuzz::Input;
using ntrfc::fuzz::same_frame;

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void check_parsers(const CanFrame& f, std::uint8_t base) {
  const int op = opcode_of(f, base);
  FUZZ_CHECK(op >= -1 && op <= 15);
  if (op >= 0) FUZZ_CHECK(!f.extended() && !f.rtr() && !f.error() && f.identifier() == identifier(base, static_cast<std::uint8_t>(op)));
  std::uint32_t cpf = 0, cpt = 0;
  if (parse_counts_per_unit(f, base, cpf, cpt)) {
    std::uint8_t d[8];
    put_be32(d, cpf);
    put_be32(d + 4, cpt);
    FUZZ_CHECK(same_frame(CanFrame::standard(identifier(base, kReadCountsPerUnit), 8, d), f));
  }
  int part = -1;
  float a = 0, b = 0;
  if (parse_matrix_part(f, base, part, a, b)) {
    FUZZ_CHECK(part >= 0 && part <= 2);
    std::uint8_t d[8];
    put_be_f32(d, a);
    put_be_f32(d + 4, b);
    FUZZ_CHECK(same_frame(CanFrame::standard(identifier(base, static_cast<std::uint8_t>(kReadMatrixRowA + part)), 8, d), f));
  }
}

StrainGauges gauges(Input& in) {
  StrainGauges s;
  s.status = in.u16();
  for (auto& g : s.sg) g = static_cast<std::int16_t>(in.u16());
  return s;
}

bool same_gauges(const StrainGauges& a, const StrainGauges& b) { return a.status == b.status && a.sg == b.sg; }

void check_builders(Input& in, std::uint8_t base) {
  std::array<float, 6> row;
  for (auto& v : row) {
    const std::uint32_t u = in.u32();
    std::memcpy(&v, &u, sizeof v);
  }
  std::array<CanFrame, 3> parts;
  matrix_row_frames(base, row, parts);
  for (int k = 0; k < 3; ++k) {
    int part = -1;
    float a = 0, b = 0;
    FUZZ_CHECK(parse_matrix_part(parts[static_cast<size_t>(k)], base, part, a, b));
    FUZZ_CHECK(part == k && same_bits(a, row[static_cast<size_t>(2 * k)]) && same_bits(b, row[static_cast<size_t>(2 * k + 1)]));
  }
  const StrainGauges s = gauges(in);
  CanFrame fa, fb;
  sg_frames(base, s, fa, fb);
  SgAssembler as(base);
  FUZZ_CHECK(as.feed(fa) && as.count() == 0 && as.feed(fb) && as.count() == 1 && same_gauges(as.last(), s));
  const std::uint32_t cpf = in.u32(), cpt = in.u32();
  std::uint8_t d[8];
  put_be32(d, cpf);
  put_be32(d + 4, cpt);
  std::uint32_t got_f = 0, got_t = 0;
  FUZZ_CHECK(parse_counts_per_unit(CanFrame::standard(identifier(base, kReadCountsPerUnit), 8, d), base, got_f, got_t));
  FUZZ_CHECK(got_f == cpf && got_t == cpt);
}

/// A stream of frames into one assembler: each completed reading is the last A frame (since the
/// previous completion) and the B frame that completed it.
void check_assembler(Input& in, std::uint8_t base) {
  SgAssembler as(base);
  bool have_a = false;
  CanFrame last_a;
  for (int n = in.u8() % 24; n > 0; --n) {
    const CanFrame f = ntrfc::fuzz::frame(in);
    const int op = opcode_of(f, base);
    const std::uint32_t before = as.count();
    FUZZ_CHECK(as.feed(f) == (op >= 0));
    if (op == kReadSgA && f.len == 8) {
      have_a = true;
      last_a = f;
    }
    const bool completes = op == kReadSgB && f.len == 6 && have_a;
    FUZZ_CHECK(as.count() == before + (completes ? 1 : 0));
    if (completes) {
      CanFrame a, b;
      sg_frames(base, as.last(), a, b);
      FUZZ_CHECK(same_frame(a, last_a) && same_frame(b, f));
      have_a = false;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The reader and the sensors against an emulated board, with a third party on the bus.

using Bus = VirtualCanBus<256, 8, 8>;

/// A well-conditioned calibration for the emulated board (it inverts the matrix): a diagonal of
/// 1..256 and off-diagonal elements of at most 1/8. One byte an element, then the two counts.
Calibration board_calibration(Input& in) {
  Calibration c;
  for (int r = 0; r < 6; ++r)
    for (int k = 0; k < 6; ++k) {
      const std::uint8_t b = in.u8();
      c.matrix[static_cast<size_t>(r)][static_cast<size_t>(k)] =
          r == k ? static_cast<float>(1 + b) : static_cast<float>(static_cast<std::int8_t>(b)) / 1024.0f;
    }
  c.counts_per_force = in.u32() % 1000000u + 1u;
  c.counts_per_torque = in.u32() % 1000000u + 1u;
  return c;
}

/// The devices' endpoint, checking what they send.
class SendCheck final : public CanBus {
 public:
  using Check = void (*)(const CanFrame&, const void* ctx);
  SendCheck(CanBus& ep, Check check, const void* ctx) : ep_(ep), check_(check), ctx_(ctx) {}
  bool send(const CanFrame& f) override {
    check_(f, ctx_);
    return ep_.send(f);
  }
  bool receive(CanFrame& f) override { return ep_.receive(f); }
  bool set_filters(const CanFilter* filters, std::size_t count) override { return ep_.set_filters(filters, count); }
  CanBusState state() const override { return ep_.state(); }

 private:
  CanBus& ep_;
  Check check_;
  const void* ctx_;
};

std::uint8_t g_base = 0;  // the board's base id of the current input, for the send checks

/// The reader asks for row step() (0..5), then for the counts (step 6), nothing else.
void check_reader_request(const CanFrame& f, const void* ctx) {
  const auto& reader = **static_cast<const AtiCalibrationReader* const*>(ctx);
  const int op = opcode_of(f, g_base);
  if (reader.step() < 6) FUZZ_CHECK(op == kReadMatrixRowA && f.len == 1 && f.data[0] == reader.step());
  else FUZZ_CHECK(op == kReadCountsPerUnit && f.len == 0);
}
/// A sensor sends READ_SG requests only.
void check_sensor_request(const CanFrame& f, const void*) { FUZZ_CHECK(opcode_of(f, g_base) == kReadSgA && f.len == 0); }

bool same_calibration(const Calibration& a, const Calibration& b) {
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c)
      if (!same_bits(a.matrix[static_cast<size_t>(r)][static_cast<size_t>(c)], b.matrix[static_cast<size_t>(r)][static_cast<size_t>(c)])) return false;
  return a.counts_per_force == b.counts_per_force && a.counts_per_torque == b.counts_per_torque;
}

template <class Scalar>
struct SensorCheck {
  AtiForceTorqueSensor<Scalar>& sensor;
  bool tare_pending = false;
  std::uint32_t last_count = 0;

  void read() {
    ntrfc::Cartesian<Scalar, 6> F = ntrfc::Cartesian<Scalar, 6>::Constant(Scalar(-7));
    const DeviceStatus st = sensor.read_wrench(F);
    const std::uint32_t count = sensor.sample_counter();
    FUZZ_CHECK(count >= last_count);
    last_count = count;
    if (count == 0) {
      FUZZ_CHECK(st == DeviceStatus::kStale);
      return;
    }
    FUZZ_CHECK((st == DeviceStatus::kFault) == ((sensor.status() & kStatusAnyError) != 0));
    for (int i = 0; i < 6; ++i) FUZZ_CHECK(std::isfinite(static_cast<double>(F(i))));
    if (tare_pending) {
      for (int i = 0; i < 6; ++i) FUZZ_CHECK_MSG(F(i) == Scalar(0), "the reading that is taken as the zero reads zero");
      tare_pending = false;
    }
  }
};

void run_devices(Input& in, std::uint8_t base) {
  g_base = base;
  const Calibration board_cal = board_calibration(in);
  const std::uint16_t timeout = static_cast<std::uint16_t>(1 + in.u8());
  Bus bus;
  Bus::Endpoint reader_ep, sensor_ep, sensor_f_ep, board_ep, third;
  for (Bus::Endpoint* e : {&reader_ep, &sensor_ep, &sensor_f_ep, &board_ep, &third}) bus.attach(*e);
  ntrfc::sim::AtiFtEmulator board(board_ep, base, board_cal);
  const AtiCalibrationReader* reader_ptr = nullptr;
  SendCheck reader_bus(reader_ep, check_reader_request, &reader_ptr);
  AtiCalibrationReader reader(reader_bus, base, timeout);
  reader_ptr = &reader;
  SendCheck sensor_bus(sensor_ep, check_sensor_request, nullptr), sensor_f_bus(sensor_f_ep, check_sensor_request, nullptr);
  AtiForceTorqueSensor<double> sensor(sensor_bus, base, board_cal, static_cast<std::uint16_t>(in.u8() % 4));
  AtiForceTorqueSensor<float> sensor_f(sensor_f_bus, base, board_cal);
  SensorCheck<double> check{sensor};
  SensorCheck<float> check_f{sensor_f};
  sensor.activate();
  sensor_f.activate();

  // Whether the read can have seen frames that were not the board's answers to this read: a
  // frame of the board's identifiers from the third party, or (after a restart) answers to the
  // previous read's request still on their way.
  bool tampered = false;
  int last_step = 0, starts = 0;
  AtiCalibrationReader::Result last = AtiCalibrationReader::Result::kBusy;
  auto start_reader = [&] {
    reader.start();
    tampered = starts++ > 0;
    last_step = 0;
    last = AtiCalibrationReader::Result::kBusy;
  };
  start_reader();
  for (int ops = 0; !in.empty() && ops < 2000; ++ops) {
    const std::uint8_t op = in.u8();
    switch (op % 8) {
      case 0: case 1: case 2: {
        const CanFrame f = ntrfc::fuzz::frame(in);
        tampered |= opcode_of(f, base) >= 0;
        third.send(f);
        break;
      }
      case 3:
      case 4: {  // one tick: the devices, then the board
        const AtiCalibrationReader::Result r = reader.poll();
        FUZZ_CHECK(reader.step() >= last_step && reader.step() <= 6);
        last_step = reader.step();
        if (last != AtiCalibrationReader::Result::kBusy) FUZZ_CHECK(r == last);
        last = r;
        const Calibration& c = reader.calibration();
        if (r == AtiCalibrationReader::Result::kDone) {
          FUZZ_CHECK(c.counts_per_force != 0 && c.counts_per_torque != 0 && reader.step() == 6);
          for (const auto& row : c.matrix)
            for (float v : row) FUZZ_CHECK(std::isfinite(v));
          if (!tampered) FUZZ_CHECK_MSG(same_calibration(c, board_cal), "the calibration read is the board's");
          sensor.set_calibration(c);  // as the board does
          sensor_f.set_calibration(c);
        }
        if (!tampered) FUZZ_CHECK(r != AtiCalibrationReader::Result::kBadCalibration);
        check.read();
        check_f.read();
        board.poll();
        for (CanFrame g; third.receive(g);) {
        }
        break;
      }
      case 5: start_reader(); break;
      case 6:
        sensor.tare();
        sensor_f.tare();
        check.tare_pending = check_f.tare_pending = true;
        break;
      case 7: {
        Eigen::Matrix<double, 6, 1> w;
        for (int i = 0; i < 6; ++i) w(i) = static_cast<double>(static_cast<std::int16_t>(in.u16()));
        board.set_wrench(w);
        break;
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Input in(data, size);
  const std::uint8_t base = in.u8() & 0x7F;
  check_parsers(ntrfc::fuzz::frame(in), base);
  check_builders(in, base);
  check_assembler(in, base);
  run_devices(in, base);
  return 0;
}
