// The ATI Net CAN OEM layouts pinned by golden frames (candump notation).
#include "ntrfc/hal/ati/netcan_oem.hpp"

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "../support/candump_text.hpp"
#include "ntrfc/hal/can/log.hpp"

namespace {

using namespace ntrfc::hal;
using ntrfc::test::cd;
using ntrfc::test::frame_of;


TEST(AtiNetCanOem, IdentifiersAreBaseShiftedByFourOrOpcode) {
  EXPECT_EQ(ati::identifier(0x01, ati::kReadSgA), 0x010u);
  EXPECT_EQ(ati::identifier(0x7F, ati::kReset), 0x7FCu);  // the largest base id still fits 11 bits
  EXPECT_EQ(cd(ati::request(0x0A, ati::kReadSgA)), "0A0#");
  EXPECT_EQ(cd(ati::request(0x0A, ati::kReadMatrixRowA, 3)), "0A2#03");
  EXPECT_EQ(cd(ati::request(0x0A, ati::kSetActiveCalibration, 1)), "0A6#01");
  EXPECT_EQ(ati::opcode_of(ati::request(0x0A, ati::kReadCountsPerUnit), 0x0A), 0x7);
  EXPECT_EQ(ati::opcode_of(ati::request(0x0A, ati::kReadCountsPerUnit), 0x0B), -1);
}

TEST(AtiNetCanOem, StrainGaugeFramesAreBigEndianInTheDocumentedOrder) {
  ati::StrainGauges s;
  s.status = 0x8001;
  s.sg = {0x0102, -2, 0x0304, 0x7FFF, -32768, 0x0506};
  CanFrame a, b;
  ati::sg_frames(0x0A, s, a, b);
  EXPECT_EQ(cd(a), "0A0#8001010203048000");  // status, SG0, SG2, SG4
  EXPECT_EQ(cd(b), "0A1#FFFE7FFF0506");      // SG1, SG3, SG5
}

TEST(AtiNetCanOem, AssemblerNeedsAThenB) {
  ati::SgAssembler as(0x0A);
  EXPECT_TRUE(as.feed(frame_of("0A1#FFFE7FFF0506")));  // ours, but B before A: no reading
  EXPECT_EQ(as.count(), 0u);
  EXPECT_FALSE(as.feed(frame_of("181#0000000000")));  // not from the sensor
  EXPECT_TRUE(as.feed(frame_of("0A0#8001010203048000")));
  EXPECT_TRUE(as.feed(frame_of("0A1#FFFE7FFF0506")));
  ASSERT_EQ(as.count(), 1u);
  const ati::StrainGauges& r = as.last();
  EXPECT_EQ(r.status, 0x8001);
  EXPECT_TRUE(r.status & ati::kStatusAnyError);
  const std::array<std::int16_t, 6> want = {0x0102, -2, 0x0304, 0x7FFF, -32768, 0x0506};
  EXPECT_EQ(r.sg, want);
}

TEST(AtiNetCanOem, MatrixRowsAndCountsAreBigEndian) {
  std::array<CanFrame, 3> rows;
  ati::matrix_row_frames(0x0A, {1.0f, 2.0f, -1.0f, 0.5f, 0.0f, -2.0f}, rows);
  EXPECT_EQ(cd(rows[0]), "0A2#3F80000040000000");
  EXPECT_EQ(cd(rows[1]), "0A3#BF8000003F000000");
  EXPECT_EQ(cd(rows[2]), "0A4#00000000C0000000");
  std::uint32_t cpf = 0, cpt = 0;
  ASSERT_TRUE(ati::parse_counts_per_unit(frame_of("0A7#000F4240000003E8"), 0x0A, cpf, cpt));
  EXPECT_EQ(cpf, 1000000u);
  EXPECT_EQ(cpt, 1000u);
}

TEST(AtiNetCanOem, HostAppliesCalibrationCountsAndBias) {
  ati::Calibration cal;
  for (int i = 0; i < 6; ++i) cal.matrix[static_cast<size_t>(i)][static_cast<size_t>(i)] = 2.0f;
  cal.matrix[0][1] = 1.0f;  // cross-coupling of gauge 1 into Fx
  cal.counts_per_force = 10;
  cal.counts_per_torque = 100;
  ati::StrainGauges s;
  s.sg = {110, 20, 30, 40, 50, 60};
  const std::array<std::int32_t, 6> bias = {10, 0, 0, 0, 0, 0};
  Eigen::Matrix<double, 6, 1> w;
  cal.apply(s, bias, w);
  EXPECT_DOUBLE_EQ(w(0), (2.0 * 100 + 1.0 * 20) / 10);  // 22 N
  EXPECT_DOUBLE_EQ(w(1), 2.0 * 20 / 10);
  EXPECT_DOUBLE_EQ(w(3), 2.0 * 40 / 100);
  EXPECT_DOUBLE_EQ(w(5), 2.0 * 60 / 100);
}

}  // namespace

// The sensor device against the emulated board on the in-process bus.
#include <cmath>

#include "ntrfc/hal/ati/ati_calibration_reader.hpp"
#include "ntrfc/hal/ati/ati_ft_sensor.hpp"
#include "ntrfc/hal/can/virtual_bus.hpp"
#include "ntrfc/sim/ati_ft_emulator.hpp"

namespace {

using ntrfc::hal::AtiForceTorqueSensor;
using ntrfc::hal::DeviceStatus;
using W = Eigen::Matrix<double, 6, 1>;

ati::Calibration mini45_like() {
  // A well-conditioned, cross-coupled matrix; SI units with 1 count = 1/16 N, 1/1000 N m.
  ati::Calibration c;
  const float m[6][6] = {{0.9f, 0.05f, -0.02f, 0.01f, 0.0f, 0.03f}, {0.04f, 1.1f, 0.02f, 0.0f, -0.01f, 0.0f},
                         {0.0f, -0.03f, 0.8f, 0.02f, 0.01f, 0.0f},  {0.01f, 0.0f, 0.0f, 1.2f, 0.05f, -0.02f},
                         {0.0f, 0.02f, -0.01f, 0.03f, 0.95f, 0.0f}, {0.02f, 0.0f, 0.01f, 0.0f, -0.04f, 1.05f}};
  for (int r = 0; r < 6; ++r)
    for (int k = 0; k < 6; ++k) c.matrix[static_cast<size_t>(r)][static_cast<size_t>(k)] = m[r][k];
  c.counts_per_force = 16;
  c.counts_per_torque = 1000;
  return c;
}

struct FtRig {
  VirtualCanBus<64, 4, 4> bus;
  VirtualCanBus<64, 4, 4>::Endpoint host, board;
  ntrfc::sim::AtiFtEmulator emu{board, 0x0A, mini45_like()};
  AtiForceTorqueSensor<double> sensor{host, 0x0A, mini45_like()};
  FtRig() {
    bus.attach(host);
    bus.attach(board);
  }
  DeviceStatus tick(W& out) {
    emu.poll();
    Eigen::Matrix<double, 6, 1> w;
    const DeviceStatus s = sensor.read_wrench(w);
    out = w;
    return s;
  }
};

TEST(AtiSensor, ReadsTheWrenchThroughTheCalibration) {
  FtRig r;
  ASSERT_EQ(r.sensor.activate(), ntrfc::hal::Result::kOk);
  W applied;
  applied << 12.5, -7.0, 30.0, 0.8, -1.2, 0.3;
  r.emu.set_wrench(applied);
  W got;
  ASSERT_EQ(r.tick(got), DeviceStatus::kOk);
  // Quantisation: half a count through C^-1 and back, per axis.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got(i), applied(i), 0.1);
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(got(i), applied(i), 0.002);
  EXPECT_EQ(r.sensor.sample_counter(), 1u);
}

TEST(AtiSensor, TareRemovesTheOffsetOnTheHost) {
  FtRig r;
  r.sensor.activate();
  W offset;
  offset << 300, -200, 150, 80, -60, 40;  // gauge offsets of an unloaded sensor
  r.emu.set_offset(offset);
  W got;
  r.tick(got);
  EXPECT_GT(got.head<3>().norm(), 10.0);  // the offset reads as a large force
  r.sensor.tare();
  r.tick(got);
  EXPECT_LT(got.norm(), 1e-9);
  W applied = W::Zero();
  applied(2) = -20;
  r.emu.set_wrench(applied);
  r.tick(got);
  EXPECT_NEAR(got(2), -20, 0.1);
}

TEST(AtiSensor, SilenceBecomesStaleAndSaturationAFault) {
  FtRig r;
  r.sensor.activate();
  W got;
  ASSERT_EQ(r.tick(got), DeviceStatus::kOk);
  r.emu.set_silent(true);
  EXPECT_EQ(r.tick(got), DeviceStatus::kOk);     // 1 tick without a new sample: tolerated
  EXPECT_EQ(r.tick(got), DeviceStatus::kOk);     // 2
  EXPECT_EQ(r.tick(got), DeviceStatus::kStale);  // 3 > stale_ticks
  r.emu.set_silent(false);
  r.tick(got);
  EXPECT_EQ(r.tick(got), DeviceStatus::kOk);
  W huge = W::Zero();
  huge(0) = 5000;  // 80,000 counts: beyond int16
  r.emu.set_wrench(huge);
  EXPECT_EQ(r.tick(got), DeviceStatus::kFault);
  EXPECT_TRUE(r.sensor.status() & ati::kStatusAnyError);
}

TEST(AtiSensor, CalibrationIsReadOverTheBusThenUsed) {
  FtRig r;
  ati::Calibration wrong;  // what a board starts with before the read-out: nothing sensible
  r.sensor.set_calibration(wrong);
  ntrfc::hal::ati::AtiCalibrationReader reader(r.host, 0x0A, 10);
  reader.start();
  auto result = ntrfc::hal::ati::AtiCalibrationReader::Result::kBusy;
  int ticks = 0;
  for (; ticks < 100 && result == ntrfc::hal::ati::AtiCalibrationReader::Result::kBusy; ++ticks) {
    r.emu.poll();
    result = reader.poll();
  }
  ASSERT_EQ(result, ntrfc::hal::ati::AtiCalibrationReader::Result::kDone);
  EXPECT_EQ(ticks, 7);  // six rows and the counts, one request in flight per tick
  const ati::Calibration want = mini45_like();
  EXPECT_EQ(reader.calibration().matrix, want.matrix);  // f32 carried bit for bit
  EXPECT_EQ(reader.calibration().counts_per_force, 16u);
  EXPECT_EQ(reader.calibration().counts_per_torque, 1000u);
  r.sensor.set_calibration(reader.calibration());
  r.sensor.activate();
  W applied;
  applied << 12.5, -7.0, 30.0, 0.8, -1.2, 0.3;
  r.emu.set_wrench(applied);
  W got;
  ASSERT_EQ(r.tick(got), DeviceStatus::kOk);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got(i), applied(i), 0.1);
}

TEST(AtiSensor, CalibrationReadOutTimesOutOnASilentBoard) {
  FtRig r;
  r.emu.set_silent(true);
  ntrfc::hal::ati::AtiCalibrationReader reader(r.host, 0x0A, 10);
  reader.start();
  auto result = ntrfc::hal::ati::AtiCalibrationReader::Result::kBusy;
  int ticks = 0;
  for (; ticks < 100 && result == ntrfc::hal::ati::AtiCalibrationReader::Result::kBusy; ++ticks) {
    r.emu.poll();
    result = reader.poll();
  }
  EXPECT_EQ(result, ntrfc::hal::ati::AtiCalibrationReader::Result::kTimeout);
  EXPECT_EQ(ticks, 11);
  EXPECT_EQ(reader.step(), 0);
}

// The sensor's own lifecycle: configure() reads the calibration over the bus (busy a tick per
// request) and uses it; on a silent board it fails and says at which step.
TEST(AtiSensor, ConfigureReadsTheCalibrationAndSaysWhereItFailed) {
  using ntrfc::hal::Result;
  {
    FtRig r;
    AtiForceTorqueSensor<double> sensor{r.host, 0x0A, ati::Calibration{}, 2, 10};
    Result res = Result::kBusy;
    int ticks = 0;
    for (; ticks < 100 && res == Result::kBusy; ++ticks) {
      res = sensor.configure();
      r.emu.poll();
    }
    ASSERT_EQ(res, Result::kOk);
    EXPECT_EQ(ticks, 8);  // the first request, six rows and the counts answered, then done
    EXPECT_EQ(sensor.calibration().matrix, mini45_like().matrix);
    EXPECT_EQ(sensor.configure(), Result::kOk);  // configured: nothing more to read
  }
  {
    FtRig r;
    r.emu.set_silent(true);
    AtiForceTorqueSensor<double> sensor{r.host, 0x0A, ati::Calibration{}, 2, 10};
    Result res = Result::kBusy;
    for (int ticks = 0; ticks < 100 && res == Result::kBusy; ++ticks) {
      res = sensor.configure();
      r.emu.poll();
    }
    ASSERT_EQ(res, Result::kError);
    ntrfc::hal::Text why;
    sensor.describe_error(why);
    EXPECT_STREQ(why.c_str(), "calibration read-out timed out at step 0");
  }
}

// An element the float sensor cannot carry is a bad calibration, as in the board configuration
// (|element| <= 1e9): the reader took -3e38, and the float wrench overflowed to -inf (found by
// tests/fuzz/fuzz_ati).
TEST(AtiSensor, ImplausibleCalibrationIsRefused) {
  using R = ntrfc::hal::ati::AtiCalibrationReader::Result;
  for (const float v : {-3.0e38f, 1.5e9f, 1e9f}) {
    VirtualCanBus<64, 4, 4> bus;
    VirtualCanBus<64, 4, 4>::Endpoint host, board;
    bus.attach(host);
    bus.attach(board);
    ati::Calibration cal = mini45_like();
    cal.matrix[0][5] = v;
    ntrfc::sim::AtiFtEmulator emu{board, 0x0A, cal};
    ntrfc::hal::ati::AtiCalibrationReader reader(host, 0x0A, 10);
    reader.start();
    R result = R::kBusy;
    for (int ticks = 0; ticks < 100 && result == R::kBusy; ++ticks) {
      emu.poll();
      result = reader.poll();
    }
    EXPECT_EQ(result, v == 1e9f ? R::kDone : R::kBadCalibration) << v;
  }
}

}  // namespace
