// The operator's input devices behind one interface, for ntrfc-station: each station cycle the
// station asks its device for the operator's command (a twist in the arm's {M} frame, m/s and
// rad/s, and the emergency-stop and reset buttons) and hands it the force the board reflects.
//
// Devices here: a scripted profile (a TOML file of points, linear between them, and button
// events), a 3Dconnexion SpaceMouse through libspnav (spacenavd's socket: displacement -> twist
// with a dead zone and per-axis scaling; button 0 the emergency stop, button 1 the reset) and the
// keyboard in a terminal (each key press steps one axis' rate). A force-reflecting master (a
// PHANToM, a Sigma.7 through its vendor's SDK) is one more InputDevice: poll() reads the handle's
// displacement, reflect() drives its motors (docs/operator.md, "Bringing a master device").
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ntrfc::station {

/// What the operator commands in one station cycle.
struct OperatorCommand {
  std::array<double, 6> twist{};  ///< vx vy vz (m/s), wx wy wz (rad/s) in {M}
  // Button events of this cycle; the station latches the emergency stop (pressed, it stays pressed
  // until a release or a reset).
  bool estop = false;    ///< the emergency-stop button went down
  bool release = false;  ///< the emergency stop is released (scripted profiles)
  bool reset = false;    ///< the reset button went down: release, and ask the board to reset
  bool quit = false;     ///< the operator ends the session
};

class InputDevice {
 public:
  virtual ~InputDevice() = default;
  /// "" when the device is ready, or one line naming the device and why not.
  virtual std::string open() = 0;
  /// The operator's command at station time t_s (s since the station started). false: the device
  /// is lost (the station then stops the arm and ends).
  virtual bool poll(double t_s, OperatorCommand& out) = 0;
  /// The force the board reflects (N, {M}), every cycle a reflection arrived. A force-reflecting
  /// master renders it; the others ignore it.
  virtual void reflect(const std::array<double, 3>& F_N) { (void)F_N; }
  virtual const char* name() const = 0;
};

/// A scripted profile: the twist linear between points (held after the last), buttons at times.
///
///   [[point]]            # one per point, t increasing
///   t = 1.0              # s
///   twist = [0.1, 0, 0, 0, 0, 0]
///   [[event]]
///   t = 5.0
///   action = "estop"     # "estop" (press), "release", "reset" (release and reset), "quit"
struct Script {
  struct Point {
    double t_s;
    std::array<double, 6> twist;
  };
  struct Event {
    double t_s;
    enum Action { kEstop, kRelease, kReset, kQuit } action;
  };
  std::vector<Point> points;
  std::vector<Event> events;
};
/// Parses a profile; "" or one line "FILE: field: reason".
std::string load_script(const std::string& path, Script& out);
std::unique_ptr<InputDevice> make_scripted(Script script);

/// The SpaceMouse's mapping: counts (spacenavd reports about +-350 at full deflection) to twist.
struct SpaceMouseMapping {
  int deadzone_counts = 20;                                       ///< |count| below: 0
  std::array<double, 6> scale{2e-4, 2e-4, 2e-4, 1e-3, 1e-3, 1e-3};  ///< m/s (rad/s) per count beyond the dead zone
  std::array<int, 6> axis{0, 1, 2, 3, 4, 5};                      ///< twist axis i takes the device's axis[i]
  std::array<int, 6> sign{1, 1, 1, 1, 1, 1};
  int estop_button = 0, reset_button = 1;
};
/// Through libspnav (spacenavd's UNIX socket; $SPNAV_SOCKET names another).
std::unique_ptr<InputDevice> make_spacemouse(const SpaceMouseMapping& m);
/// The mapping applied to one motion report (exposed for tests).
std::array<double, 6> map_motion(const SpaceMouseMapping& m, const std::array<int, 6>& counts);

/// The keyboard in a terminal (stdin in raw mode): each press steps one axis' rate.
///   l / j  +x / -x     i / k  +y / -y     o / u  +z / -z     (shift: the same about the axes)
///   space  every rate to 0      x  emergency stop      c  release and reset      q  quit
struct KeyboardSteps {
  double linear_mps = 0.01, angular_radps = 0.05;
};
std::unique_ptr<InputDevice> make_keyboard(const KeyboardSteps& s);

}  // namespace ntrfc::station
