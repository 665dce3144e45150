// The SDO client's uploads (CiA 301 §7.2.4.3) against a server scripted frame by frame on the
// in-process bus: expedited, segmented with the toggle, truncation into the fixed buffer, the
// server's abort, the client's own aborts (toggle, overlong, timeout).
#include "ntrfc/hal/canopen/sdo_client.hpp"

#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ntrfc/hal/can/virtual_bus.hpp"

namespace {

using namespace ntrfc::hal;
using canopen::SdoClient;
using Bus = VirtualCanBus<64, 4, 8>;
constexpr std::uint8_t kNode = 5;

struct Rig {
  Bus bus;
  Bus::Endpoint client_ep, server_ep;
  SdoClient sdo{client_ep};
  std::uint64_t now_us = 0;

  Rig() {
    bus.attach(client_ep);
    bus.attach(server_ep);
  }
  /// The one request the client has sent since the last call (fails the test if not exactly one).
  CanFrame request() {
    CanFrame f;
    EXPECT_TRUE(server_ep.receive(f)) << "no request";
    CanFrame more;
    EXPECT_FALSE(server_ep.receive(more)) << "more than one request";
    EXPECT_EQ(f.identifier(), cia301::kSdoRxBase + kNode);
    EXPECT_EQ(f.len, 8);
    return f;
  }
  bool nothing_sent() {
    CanFrame f;
    return !server_ep.receive(f);
  }
  /// The server's reply, delivered to the client; whether the client took it.
  bool reply(std::initializer_list<std::uint8_t> bytes) {
    std::uint8_t d[8] = {0};
    int i = 0;
    for (std::uint8_t b : bytes) d[i++] = b;
    EXPECT_TRUE(server_ep.send(CanFrame::standard(cia301::kSdoTxBase + kNode, 8, d)));
    CanFrame f;
    bool taken = false;
    while (client_ep.receive(f)) taken = sdo.on_frame(f) || taken;
    return taken;
  }
  SdoClient::Status poll(std::uint32_t timeout_us = 100000) { return sdo.poll(now_us, timeout_us); }
  /// One segment response: toggle t, the bytes, c on the last.
  bool segment(bool t, const std::string& bytes, bool last) {
    std::vector<std::uint8_t> d(8, 0);
    d[0] = static_cast<std::uint8_t>((t ? 0x10 : 0) | ((7 - bytes.size()) << 1) | (last ? 1 : 0));
    for (std::size_t i = 0; i < bytes.size(); ++i) d[1 + i] = static_cast<std::uint8_t>(bytes[i]);
    return reply({d[0], d[1], d[2], d[3], d[4], d[5], d[6], d[7]});
  }
  /// Serves `text` as a segmented upload of 0x1008 sub 0, checking each segment request's toggle.
  void serve_segmented(const std::string& text) {
    ASSERT_TRUE(reply({0x41, 0x08, 0x10, 0x00, static_cast<std::uint8_t>(text.size()), 0, 0, 0}));
    bool t = false;
    for (std::size_t off = 0; off < text.size(); off += 7) {
      ASSERT_EQ(poll(), SdoClient::Status::kBusy);
      const CanFrame q = request();
      ASSERT_EQ(q.data[0], t ? 0x70 : 0x60) << "segment request at byte " << off;
      const std::string part = text.substr(off, 7);
      ASSERT_TRUE(segment(t, part, off + 7 >= text.size()));
      t = !t;
    }
  }
};

TEST(SdoUpload, ExpeditedFourBytes) {
  Rig r;
  r.sdo.upload(kNode, 0x1018, 1, r.now_us);
  const CanFrame q = r.request();
  EXPECT_EQ(q.data[0], 0x40);
  EXPECT_EQ(cia301::get_le(q.data.data() + 1, 2), 0x1018u);
  EXPECT_EQ(q.data[3], 1);
  EXPECT_EQ(r.poll(), SdoClient::Status::kBusy);
  ASSERT_TRUE(r.reply({0x43, 0x18, 0x10, 0x01, 0x46, 0x52, 0x54, 0x4E}));
  EXPECT_EQ(r.poll(), SdoClient::Status::kDone);
  EXPECT_EQ(r.sdo.value(), 0x4E545246u);
  EXPECT_EQ(r.sdo.size(), 4);
  EXPECT_FALSE(r.sdo.segmented());
  EXPECT_TRUE(r.nothing_sent());
}

TEST(SdoUpload, ExpeditedOneByteAndSizeUnindicated) {
  Rig r;
  r.sdo.upload(kNode, 0x6061, 0, r.now_us);
  r.request();
  ASSERT_TRUE(r.reply({0x4F, 0x61, 0x60, 0x00, 0x08, 0xAA, 0xBB, 0xCC}));  // n = 3: one byte
  EXPECT_EQ(r.poll(), SdoClient::Status::kDone);
  EXPECT_EQ(r.sdo.size(), 1);
  EXPECT_EQ(r.sdo.value(), 8u);

  r.sdo.upload(kNode, 0x1000, 0, r.now_us);
  r.request();
  ASSERT_TRUE(r.reply({0x42, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}));  // e = 1, s = 0: four bytes
  EXPECT_EQ(r.poll(), SdoClient::Status::kDone);
  EXPECT_EQ(r.sdo.value(), 0x00020192u);
}

TEST(SdoUpload, SegmentedTogglesUntilTheLastSegment) {
  Rig r;
  r.sdo.upload(kNode, 0x1008, 0, r.now_us);
  r.request();
  r.serve_segmented("Servo drive X-402");  // 17 bytes: segments of 7, 7, 3
  EXPECT_EQ(r.poll(), SdoClient::Status::kDone);
  EXPECT_TRUE(r.sdo.segmented());
  ASSERT_EQ(r.sdo.size(), 17);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(r.sdo.data()), 17), "Servo drive X-402");
  EXPECT_EQ(r.sdo.announced_size(), 17u);
  EXPECT_FALSE(r.sdo.truncated());
  EXPECT_TRUE(r.nothing_sent());  // no request after the last segment
}

TEST(SdoUpload, ALongNameIsTruncatedToTheBuffer) {
  Rig r;
  const std::string name = "A manufacturer device name far longer than thirty-two bytes";
  r.sdo.upload(kNode, 0x1008, 0, r.now_us);
  r.request();
  r.serve_segmented(name);
  EXPECT_EQ(r.poll(), SdoClient::Status::kDone);
  ASSERT_EQ(r.sdo.size(), SdoClient::kUploadCapacity);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(r.sdo.data()), 32), name.substr(0, 32));
  EXPECT_TRUE(r.sdo.truncated());
  EXPECT_EQ(r.sdo.total_size(), name.size());
}

TEST(SdoUpload, AToggleErrorIsAbortedByTheClient) {
  Rig r;
  r.sdo.upload(kNode, 0x1008, 0, r.now_us);
  r.request();
  ASSERT_TRUE(r.reply({0x41, 0x08, 0x10, 0x00, 20, 0, 0, 0}));
  r.poll();
  EXPECT_EQ(r.request().data[0], 0x60);
  ASSERT_TRUE(r.segment(false, "1234567", false));
  r.poll();
  EXPECT_EQ(r.request().data[0], 0x70);
  ASSERT_TRUE(r.segment(false, "1234567", false));  // toggle not alternated
  EXPECT_EQ(r.poll(), SdoClient::Status::kAborted);
  EXPECT_EQ(r.sdo.abort_code(), canopen::sdo_abort::kToggleBit);
  EXPECT_TRUE(r.sdo.aborted_by_client());
  const CanFrame a = r.request();  // the abort, naming the object
  EXPECT_EQ(a.data[0], 0x80);
  EXPECT_EQ(cia301::get_le(a.data.data() + 1, 2), 0x1008u);
  EXPECT_EQ(cia301::get_le(a.data.data() + 4, 4), 0x05030000u);
}

TEST(SdoUpload, TheServersAbortIsReported) {
  Rig r;
  r.sdo.upload(kNode, 0x2000, 3, r.now_us);
  r.request();
  EXPECT_FALSE(r.reply({0x80, 0x01, 0x20, 0x03, 0x00, 0x00, 0x02, 0x06}));  // another object's abort
  EXPECT_EQ(r.poll(), SdoClient::Status::kBusy);
  ASSERT_TRUE(r.reply({0x80, 0x00, 0x20, 0x03, 0x00, 0x00, 0x02, 0x06}));
  EXPECT_EQ(r.poll(), SdoClient::Status::kAborted);
  EXPECT_EQ(r.sdo.abort_code(), 0x06020000u);
  EXPECT_FALSE(r.sdo.aborted_by_client());
  EXPECT_TRUE(r.nothing_sent());

  // ... and in the middle of a segmented transfer.
  r.sdo.upload(kNode, 0x1008, 0, r.now_us);
  r.request();
  ASSERT_TRUE(r.reply({0x41, 0x08, 0x10, 0x00, 30, 0, 0, 0}));
  r.poll();
  r.request();
  ASSERT_TRUE(r.reply({0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x00, 0x08}));
  EXPECT_EQ(r.poll(), SdoClient::Status::kAborted);
  EXPECT_EQ(r.sdo.abort_code(), 0x08000000u);
}

TEST(SdoUpload, TimeoutRunsFromTheLastRequest) {
  Rig r;
  r.sdo.upload(kNode, 0x1008, 0, r.now_us);
  r.request();
  r.now_us = 90000;
  EXPECT_EQ(r.poll(), SdoClient::Status::kBusy);
  ASSERT_TRUE(r.reply({0x41, 0x08, 0x10, 0x00, 20, 0, 0, 0}));
  EXPECT_EQ(r.poll(), SdoClient::Status::kBusy);  // the segment request, at 90 ms
  r.request();
  r.now_us = 190000;  // 100 ms after it: not yet more
  EXPECT_EQ(r.poll(), SdoClient::Status::kBusy);
  r.now_us = 190001;
  EXPECT_EQ(r.poll(), SdoClient::Status::kTimedOut);
  const CanFrame a = r.request();
  EXPECT_EQ(a.data[0], 0x80);
  EXPECT_EQ(cia301::get_le(a.data.data() + 4, 4), canopen::sdo_abort::kTimeout);
}

TEST(SdoUpload, OtherNodesAndObjectsAreNotTaken) {
  Rig r;
  r.sdo.upload(kNode, 0x1018, 2, r.now_us);
  r.request();
  EXPECT_FALSE(r.reply({0x43, 0x18, 0x10, 0x01, 1, 2, 3, 4}));  // sub 1, not 2
  std::uint8_t d[8] = {0x43, 0x18, 0x10, 0x02, 1, 2, 3, 4};
  ASSERT_TRUE(r.server_ep.send(CanFrame::standard(cia301::kSdoTxBase + kNode + 1, 8, d)));  // another node
  CanFrame f;
  while (r.client_ep.receive(f)) EXPECT_FALSE(r.sdo.on_frame(f));
  EXPECT_FALSE(r.segment(false, "abc", true));  // a segment, with no segmented transfer open
  EXPECT_EQ(r.poll(), SdoClient::Status::kBusy);
}

TEST(SdoUpload, AServerThatNeverEndsIsAbortedAtTheLimit) {
  Rig r;
  r.sdo.upload(kNode, 0x1008, 0, r.now_us);
  r.request();
  ASSERT_TRUE(r.reply({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}));  // size not indicated
  bool t = false;
  int segments = 0;
  while (r.poll() == SdoClient::Status::kBusy && segments < 1000) {
    r.request();
    ASSERT_TRUE(r.segment(t, "xxxxxxx", false));
    t = !t;
    ++segments;
  }
  EXPECT_EQ(r.sdo.status(), SdoClient::Status::kAborted);
  EXPECT_EQ(r.sdo.abort_code(), canopen::sdo_abort::kOutOfMemory);
  EXPECT_EQ(segments, static_cast<int>((SdoClient::kMaxUploadBytes + 6) / 7));
  EXPECT_EQ(r.sdo.size(), SdoClient::kUploadCapacity);
}

TEST(SdoUpload, DownloadsStillConfirm) {
  Rig r;
  r.sdo.download(kNode, 0x6060, 0, 8, 1, r.now_us);
  const CanFrame q = r.request();
  EXPECT_EQ(q.data[0], 0x2F);
  EXPECT_FALSE(r.reply({0x43, 0x60, 0x60, 0x00, 8, 0, 0, 0}));  // an upload reply is not a confirmation
  ASSERT_TRUE(r.reply({0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(r.poll(), SdoClient::Status::kDone);
}

}  // namespace
