// ntrfc-station's input devices: the scripted profile's parser and timing, the SpaceMouse's
// mapping, and the SpaceMouse through Debian's libspnav against a fake spacenavd that speaks the
// daemon's protocol on a UNIX socket (there is no device here): the v1 protocol handshake (the
// client's REQ_CHANGE_PROTO, answered with the version), then 8 x int32 events (motion: type 0,
// x y z rx ry rz, period; button: type 1 press / 2 release, the button's number).
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <thread>

#include <gtest/gtest.h>

#include "../support/temp_path.hpp"
#include "ntrfc/station/input.hpp"

namespace {

using namespace ntrfc::station;

std::string write_file(const std::string& name, const std::string& text) {
  const std::string p = ntrfc::test::temp_path(name);
  std::ofstream(p) << text;
  return p;
}

TEST(StationScript, InterpolatesBetweenPointsHoldsAfterAndFiresEventsOnce) {
  const std::string p = write_file("p.toml", R"(
[[point]]
t = 1.0
twist = [0, 0, 0, 0, 0, 0]
[[point]]
t = 2.0
twist = [0.1, -0.2, 0, 0, 0, 0.5]
[[event]]
t = 3.0
action = "estop"
[[event]]
t = 2.5
action = "reset"
)");
  Script s;
  ASSERT_EQ(load_script(p, s), "");
  auto d = make_scripted(s);
  ASSERT_EQ(d->open(), "");
  OperatorCommand c;
  ASSERT_TRUE(d->poll(0.5, c));
  EXPECT_EQ(c.twist[0], 0.0);
  c = {};
  d->poll(1.5, c);
  EXPECT_DOUBLE_EQ(c.twist[0], 0.05);
  EXPECT_DOUBLE_EQ(c.twist[1], -0.1);
  EXPECT_DOUBLE_EQ(c.twist[5], 0.25);
  EXPECT_FALSE(c.estop || c.reset);
  c = {};
  d->poll(2.6, c);  // held after the last point; the reset (sorted before the e-stop) fires
  EXPECT_DOUBLE_EQ(c.twist[0], 0.1);
  EXPECT_TRUE(c.reset);
  EXPECT_FALSE(c.estop);
  c = {};
  d->poll(3.1, c);
  EXPECT_TRUE(c.estop);
  EXPECT_FALSE(c.reset);
  c = {};
  d->poll(4.0, c);  // each event once
  EXPECT_FALSE(c.estop || c.reset);
}

TEST(StationScript, BadProfilesAreRefusedInOneLineNamingTheField) {
  struct Case {
    const char* text;
    const char* expect;
  };
  for (const Case& k : {Case{"", "point: at least one [[point]] (t, twist) is needed"},
                        Case{"[[point]]\nt = 0\ntwist = [0, 0, 0]\n", "point[0].twist: must be 6 numbers (vx vy vz m/s, wx wy wz rad/s)"},
                        Case{"[[point]]\nt = 1\ntwist = [0,0,0,0,0,0]\n[[point]]\nt = 1\ntwist = [0,0,0,0,0,0]\n",
                             "point[1].t: must be after the point before"},
                        Case{"[[point]]\nt = 0\ntwist = [0,0,0,0,0,\"a\"]\n", "point[0].twist[5]: must be a finite number"},
                        Case{"[[point]]\nt = 0\ntwist = [0,0,0,0,0,0]\nspeed = 3\n", "point[0].speed: not a field of a point (t, twist)"},
                        Case{"[[point]]\nt = 0\ntwist = [0,0,0,0,0,0]\n[[event]]\nt = 1\naction = \"jump\"\n",
                             "event[0].action: must be \"estop\", \"release\", \"reset\" or \"quit\""},
                        Case{"rate = 3\n", "rate: not a field of a profile (point, event)"}}) {
    const std::string p = write_file("bad.toml", k.text);
    Script s;
    const std::string err = load_script(p, s);
    EXPECT_EQ(err, p + ": " + k.expect) << k.text;
    EXPECT_EQ(err.find('\n'), std::string::npos);
  }
  Script s;
  const std::string missing = ntrfc::test::temp_path("none.toml");
  EXPECT_EQ(load_script(missing, s).rfind(missing, 0), 0u);
}

TEST(SpaceMouseMapping, DeadZoneScaleAxesAndSignsAreContinuous) {
  SpaceMouseMapping m;
  m.deadzone_counts = 20;
  m.scale = {1e-3, 1e-3, 1e-3, 1e-2, 1e-2, 1e-2};
  m.axis = {0, 2, 1, 3, 5, 4};  // spacenavd's y is up: swap y and z
  m.sign = {1, -1, 1, 1, 1, -1};
  EXPECT_EQ(map_motion(m, {20, -20, 0, 0, 0, 0}), (std::array<double, 6>{}));
  const auto t = map_motion(m, {21, 100, -350, 120, -30, 40});
  EXPECT_DOUBLE_EQ(t[0], 1e-3);           // one count beyond the dead zone
  EXPECT_DOUBLE_EQ(t[1], -1e-3 * -330);   // device z, sign -1
  EXPECT_DOUBLE_EQ(t[2], 1e-3 * 80);      // device y
  EXPECT_DOUBLE_EQ(t[3], 1e-2 * 100);
  EXPECT_DOUBLE_EQ(t[4], 1e-2 * 20);      // device rz
  EXPECT_DOUBLE_EQ(t[5], -1e-2 * -10);    // device ry, sign -1
}

/// spacenavd's side of the socket, for one client.
class FakeSpacenavd {
 public:
  explicit FakeSpacenavd(const std::string& path) : path_(path) {
    ::unlink(path.c_str());
    listen_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    EXPECT_EQ(::bind(listen_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0) << path;
    EXPECT_EQ(::listen(listen_, 1), 0);
    thread_ = std::thread([this] {
      client_ = ::accept(listen_, nullptr, nullptr);
      std::int32_t req = 0;
      if (::read(client_, &req, sizeof req) == sizeof req) {
        request_ = req;
        // The protocol change request: REQ_TAG | REQ_CHANGE_PROTO | version; answered in kind.
        if ((static_cast<std::uint32_t>(req) & 0xffffff00u) == 0x7faa5500u) {
          const std::int32_t resp = static_cast<std::int32_t>(0x7faa5500u | 1u);
          (void)::write(client_, &resp, sizeof resp);
        }
      }
      connected_ = true;
    });
  }
  ~FakeSpacenavd() {
    if (thread_.joinable()) thread_.join();
    if (client_ >= 0) ::close(client_);
    ::close(listen_);
    ::unlink(path_.c_str());
  }
  bool wait_connected() {
    for (int i = 0; i < 200 && !connected_; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (thread_.joinable()) thread_.join();
    return connected_;
  }
  void motion(int x, int y, int z, int rx, int ry, int rz) { send({0, x, y, z, rx, ry, rz, 16}); }
  void button(int b, bool press) { send({press ? 1 : 2, b, press ? 1 : 0, 0, 0, 0, 0, 0}); }
  void hang_up() {
    ::close(client_);
    client_ = -1;
  }
  std::int32_t request() const { return request_; }

 private:
  void send(std::array<std::int32_t, 8> d) { ASSERT_EQ(::write(client_, d.data(), sizeof d), static_cast<ssize_t>(sizeof d)); }
  std::string path_;
  int listen_ = -1, client_ = -1;
  std::atomic<bool> connected_{false};
  std::int32_t request_ = 0;
  std::thread thread_;
};

/// Polls until the twist's first axis is what is expected (libspnav's reads are asynchronous to
/// the writes above): the last command.
OperatorCommand poll_until(InputDevice& d, const std::function<bool(const OperatorCommand&)>& done) {
  OperatorCommand c;
  for (int i = 0; i < 400; ++i) {
    c = {};
    EXPECT_TRUE(d.poll(0, c));
    if (done(c)) return c;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return c;
}

TEST(SpaceMouse, ThroughLibspnavAgainstAFakeSpacenavd) {
  const std::string sock = "/tmp/ntrfc_spnav." + std::to_string(::getpid()) + ".sock";  // sun_path: 108 bytes at most
  FakeSpacenavd daemon(sock);
  ::setenv("SPNAV_SOCKET", sock.c_str(), 1);
  SpaceMouseMapping m;  // defaults: dead zone 20, 2e-4 m/s and 1e-3 rad/s per count
  auto d = make_spacemouse(m);
  ASSERT_EQ(d->open(), "");
  ASSERT_TRUE(daemon.wait_connected());
  EXPECT_EQ(static_cast<std::uint32_t>(daemon.request()), 0x7faa5501u);  // libspnav asked for protocol v1

  daemon.motion(120, 0, -50, 0, 0, 220);
  OperatorCommand c = poll_until(*d, [](const OperatorCommand& k) { return k.twist[0] != 0; });
  EXPECT_DOUBLE_EQ(c.twist[0], 2e-4 * 100);
  EXPECT_DOUBLE_EQ(c.twist[2], 2e-4 * -30);
  EXPECT_DOUBLE_EQ(c.twist[5], 1e-3 * 200);
  EXPECT_FALSE(c.estop);
  // No new report: the last deflection holds (spacenavd reports changes only).
  c = {};
  d->poll(0, c);
  EXPECT_DOUBLE_EQ(c.twist[0], 2e-4 * 100);

  daemon.button(0, true);  // the emergency stop
  c = poll_until(*d, [](const OperatorCommand& k) { return k.estop; });
  EXPECT_TRUE(c.estop);
  daemon.button(0, false);  // a release event is no reset
  daemon.button(1, true);
  c = poll_until(*d, [](const OperatorCommand& k) { return k.reset; });
  EXPECT_TRUE(c.reset);
  EXPECT_FALSE(c.estop);

  daemon.motion(0, 0, 0, 0, 0, 0);  // let go: nothing commanded
  c = poll_until(*d, [](const OperatorCommand& k) { return k.twist[0] == 0; });
  EXPECT_EQ(c.twist, (std::array<double, 6>{}));

  daemon.motion(300, 0, 0, 0, 0, 0);
  poll_until(*d, [](const OperatorCommand& k) { return k.twist[0] != 0; });
  daemon.hang_up();  // the daemon goes away: the device is lost and commands nothing
  bool lost = false;
  for (int i = 0; i < 400 && !lost; ++i) {
    c = {};
    lost = !d->poll(0, c);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_TRUE(lost);
  ::unsetenv("SPNAV_SOCKET");
}

TEST(SpaceMouse, NoDaemonIsOneLine) {
  ::setenv("SPNAV_SOCKET", "/tmp/ntrfc_no_such_spnav.sock", 1);
  auto d = make_spacemouse({});
  const std::string err = d->open();
  EXPECT_NE(err.find("spacemouse: cannot connect to spacenavd (/tmp/ntrfc_no_such_spnav.sock)"), std::string::npos) << err;
  ::unsetenv("SPNAV_SOCKET");
}

}  // namespace
