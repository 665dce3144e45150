// CiA 301 frames against golden frames written out by hand from the standard's layouts
// (little-endian data, predefined connection set), in candump notation.
#include "ntrfc/hal/canopen/cia301.hpp"

#include <string>

#include <gtest/gtest.h>

#include "../support/candump_text.hpp"
#include "ntrfc/hal/can/log.hpp"

namespace {

using namespace ntrfc::hal;
using ntrfc::test::cd;
using ntrfc::test::frame_of;
using namespace ntrfc::hal::cia301;


TEST(Cia301, BuildersMatchGoldenFrames) {
  EXPECT_EQ(cd(nmt(NmtCommand::kStart, 5)), "000#0105");
  EXPECT_EQ(cd(nmt(NmtCommand::kPreOperational, 0)), "000#8000");
  EXPECT_EQ(cd(nmt(NmtCommand::kResetCommunication, 2)), "000#8202");
  EXPECT_EQ(cd(sync_frame()), "080#");
  EXPECT_EQ(cd(rpdo1_csp(3, 0x000F, 1000)), "203#0F00E8030000");
  EXPECT_EQ(cd(rpdo1_csp(1, 0x0006, -2)), "201#0600FEFFFFFF");
  EXPECT_EQ(cd(sdo_download(2, 0x6060, 0x00, 8, 1)), "602#2F60600008000000");        // modes of operation = CSP
  EXPECT_EQ(cd(sdo_download(2, 0x6040, 0x00, 0x0006, 2)), "602#2B40600006000000");
  EXPECT_EQ(cd(sdo_download(2, 0x1400, 0x01, 0x00000202, 4)), "602#2300140102020000");  // RPDO1 COB-ID
  EXPECT_EQ(cd(sdo_upload_request(2, 0x6041, 0x00)), "602#4041600000000000");
  EXPECT_EQ(cd(heartbeat(5, NmtState::kOperational)), "705#05");
}

TEST(Cia301, ParsersReadGoldenFrames) {
  Tpdo1 t{};
  ASSERT_TRUE(parse_tpdo1(frame_of("183#271610270000"), t));
  EXPECT_EQ(t.node, 3);
  EXPECT_EQ(t.statusword, 0x1627);
  EXPECT_EQ(t.position_counts, 10000);
  ASSERT_TRUE(parse_tpdo1(frame_of("181#3706F0D8FFFF"), t));
  EXPECT_EQ(t.position_counts, -10000);

  SdoResponse r;
  ASSERT_TRUE(parse_sdo_response(frame_of("582#6060600000000000"), r));
  EXPECT_EQ(r.kind, SdoReply::kDownloadOk);
  EXPECT_EQ(r.node, 2);
  EXPECT_EQ(r.index, 0x6060);
  ASSERT_TRUE(parse_sdo_response(frame_of("582#8060600011000906"), r));
  EXPECT_EQ(r.kind, SdoReply::kAbort);
  EXPECT_EQ(r.value, 0x06090011u);  // sub-index does not exist
  ASSERT_TRUE(parse_sdo_response(frame_of("582#4B41600027060000"), r));
  EXPECT_EQ(r.kind, SdoReply::kUploadData);
  EXPECT_EQ(r.size, 2);
  EXPECT_EQ(r.value, 0x0627u);
  ASSERT_TRUE(parse_sdo_response(frame_of("582#4F61600008000000"), r));
  EXPECT_EQ(r.size, 1);
  EXPECT_EQ(r.value, 8u);
  ASSERT_TRUE(parse_sdo_response(frame_of("582#4364600040E20100"), r));
  EXPECT_EQ(r.size, 4);
  EXPECT_EQ(r.value, 123456u);

  std::uint8_t node = 0;
  NmtState st{};
  ASSERT_TRUE(parse_heartbeat(frame_of("705#7F"), node, st));
  EXPECT_EQ(node, 5);
  EXPECT_EQ(st, NmtState::kPreOperational);
  ASSERT_TRUE(parse_heartbeat(frame_of("70A#00"), node, st));
  EXPECT_EQ(st, NmtState::kBootUp);

  Emcy e{};
  ASSERT_TRUE(parse_emcy(frame_of("085#1023010000000000"), e));
  EXPECT_EQ(e.node, 5);
  EXPECT_EQ(e.error_code, 0x2310);  // continuous over-current
  EXPECT_EQ(e.error_register, 0x01);
}

TEST(Cia301, ParsersRejectOtherFrames) {
  Tpdo1 t{};
  SdoResponse r;
  Emcy e{};
  std::uint8_t node;
  NmtState st;
  EXPECT_FALSE(parse_tpdo1(frame_of("203#0F00E8030000"), t));    // an RPDO, not a TPDO
  EXPECT_FALSE(parse_tpdo1(frame_of("183#2716"), t));            // short
  EXPECT_FALSE(parse_sdo_response(frame_of("602#6060600000000000"), r));  // a request id
  EXPECT_FALSE(parse_sdo_response(frame_of("582#2060600000000000"), r));  // not a response command
  EXPECT_FALSE(parse_heartbeat(frame_of("700#05"), node, st));   // node 0 does not exist
  EXPECT_FALSE(parse_emcy(frame_of("080#"), e));                 // SYNC shares the function code
}

}  // namespace
