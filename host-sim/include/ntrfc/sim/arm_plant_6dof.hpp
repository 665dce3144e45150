// The 6-dof plant on MuJoCo: the arm generated from the firmware's own chain model (one source,
// so the simulated arm and the controller's kinematics cannot drift), the wrist F/T sensor as
// MuJoCo force/torque sensors at the sensor site, the L-shaped peg holder with the peg on a
// spring along its X axis, and the taskboard the scenario places. Position-mode (CSP) servo
// amplifiers close their loops at the physics rate; in torque mode the firmware's effort is
// applied instead.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string>

#include "ntrfc/arms.hpp"
#include "ntrfc/config/board_config.hpp"
#include "ntrfc/rigid.hpp"
#include "ntrfc/serial_chain_kinematics.hpp"
#include "ntrfc/sim/scenario_6dof.hpp"

struct mjModel_;
struct mjData_;

namespace ntrfc::sim {

using Wrench6 = Vec<double, 6>;
using Q6 = Joints<double, 6>;
/// The laboratory arm's joint values: 6 or 7 (the arm's joint count), at most kMaxArmJoints.
using QArm = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1>;

/// The laboratory as a board config (config/board_config.hpp): the arm, the control rate, the
/// controller's gains and limits, the tool and the payload (holder + peg) outboard of the sensor,
/// the supervisor's limits; one bus, no layout. The lab and the 6-dof board over CAN take their
/// controller, supervisor and kinematics from it through config/controller_setup.hpp.
config::BoardConfig board_config_of(const Scenario6& s);

/// The controller's view of the laboratory: config::arm_kinematics of board_config_of(s), in the
/// controller's scalar (double or float), for the arm's N = 6 or 7 joints.
template <class S = double, int N = 6>
SerialChainConfig<S, N> lab_kinematics(const Scenario6& s);

/// The tool frame {T} in the base at joint angles q, from the firmware's kinematics of the
/// scenario's arm (lab_kinematics).
Transform<double> lab_tool_pose_B(const Scenario6& s, const QArm& q);

/// The MJCF text of the laboratory (arm, sensor, tool, environment) for a scenario.
std::string lab_mjcf(const Scenario6& s);

/// A position-mode amplifier per joint: linear interpolation of the target over the period,
/// PID with velocity feed-forward, gains from the bandwidth and the joint's inertia at the start
/// pose, velocity and torque limits, following-error detection (then it holds where it is).
struct CspAmps {
  QArm kp, kd, ki;
  QArm integral;
  QArm target_prev, target;
  double t_target_s = 0;    ///< when the current target arrived
  bool fault = false;
  bool quick_stopped = false;
  int fault_joint = -1;
  double worst_following_error_rad = 0;
};

class ArmPlant6 {
 public:
  ArmPlant6();
  ~ArmPlant6();
  ArmPlant6(const ArmPlant6&) = delete;
  ArmPlant6& operator=(const ArmPlant6&) = delete;

  /// Builds the model for `s` and puts the arm at rest at its start pose, held by the amps.
  /// "" on success, otherwise MuJoCo's reason.
  std::string load(const Scenario6& s);

  /// Advances one physics step: the amps (CSP) or the given effort (torque mode) drive the joints.
  void step();

  double t_s() const;
  /// The arm's joints: 6 or 7.
  int joint_count() const { return n_; }
  QArm q() const;
  QArm qdot() const;
  /// The joint torques gravity (and the small velocity terms) need now: a board's feed-forward.
  QArm gravity_Nm() const;
  /// The wrench the tool exerts on the arm at the sensor, in {S} (force N, moment N m about the
  /// sensor origin): what an ideal sensor reads, before noise, bias and quantisation.
  Wrench6 wrench_S_true() const;
  /// The sensor's reading: true wrench + bias + white noise, quantised to counts.
  Wrench6 wrench_S_measured();

  /// CSP: a new target (joint positions at the next SYNC). Torque mode: the effort to apply.
  void command_position(const QArm& theta_C);
  void command_effort(const QArm& effort_Nm);
  const CspAmps& amps() const { return amps_; }
  /// CiA 402 quick stop: each drive stops and holds the position where the quick stop found
  /// its joint, and takes no new target.
  void quick_stop();
  /// After a reset: the drives take targets again, starting from `theta` (where they hold).
  void release_quick_stop(const QArm& theta);
  /// Fault reset: the following-error fault cleared (the drives still hold where they are).
  void clear_fault();
  /// A seized joint (fault injection): joint `j` held where it is by a brake, or released.
  void set_brake(int j, bool on);
  /// The sum of the contact forces on the peg, in the base frame (N).
  Vec3<double> contact_force_B() const;

  /// The tool point (peg tip centre) and the peg's axis in the base frame, from the simulation.
  Vec3<double> peg_tip_B() const;
  Vec3<double> peg_axis_B() const;
  /// The tool frame at the start pose, from the firmware's kinematics (the environment is
  /// placed relative to it).
  const Transform<double>& tool_start_B() const { return T_B_T0_; }
  double spring_deflection_m() const;
  /// Largest normal force of any single contact of the peg now, N.
  double contact_normal_N() const;

  const mjModel_* model() const { return m_; }
  mjData_* data() { return d_; }

 private:
  void amps_torque(double* tau);

  Scenario6 s_;
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
  CspAmps amps_;
  bool amps_hold_ = false;  ///< torque mode after a quick stop: the drives' own position loop holds
  int n_ = 6;
  QArm effort_;
  std::array<int, kMaxArmJoints> qadr_{}, dadr_{};
  int spring_qadr_ = -1;
  int force_adr_ = -1, torque_adr_ = -1;
  int peg_body_ = -1, peg_geom_ = -1, tip_site_ = -1;
  Transform<double> T_B_T0_;
  std::mt19937_64 rng_;
};

}  // namespace ntrfc::sim
