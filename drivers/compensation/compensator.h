// From the sensor's reading to the contact wrench of A on B in B's frame about B's origin.
//
// Sign convention. The sensor reads the load its tool side carries: the wrench that the
// tool (gripper + object B) exerts on the sensor (ATI's convention; set
// `sensor.reading: sensor_on_tool` for a sensor that reports the opposite). Newton-Euler
// for the rigid payload (mass m, centre of mass c, inertia I about c, all in the sensor
// frame S) held by the sensor and touched by A:
//   reading_f = bias_f + m (g - a_c) + f_AB
//   reading_t = bias_t + c x m (g - a_c) - (I alpha + w x I w) + t_AB      (about S's origin)
// with a_c = a_S + alpha x c + w x (w x c). So f_AB, t_AB (in S, about S's origin) is the
// reading minus bias minus the payload's own wrench, and the adjoint moves it to B.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>

#include "common/wrench.h"
#include "drivers/compensation/frames.h"

namespace cfid::drivers {

struct PayloadBody {
  double mass = 0;                                      // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();        // m, sensor frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();    // kg m^2 about com, sensor axes
};
// One rigid body made of two (parallel axis theorem for the inertia).
PayloadBody combine(const PayloadBody& a, const PayloadBody& b);

// Gravity and motion of the sensor, in the sensor frame.
struct MotionState {
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);  // m/s^2
  bool has_accelerations = false;
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();   // of S's origin, no gravity
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();      // rad/s
  Eigen::Vector3d angular_acceleration = Eigen::Vector3d::Zero();  // rad/s^2
};

// Where the sensor sits on the robot's flange, and gravity in the robot's base frame.
struct FlangeMount {
  RigidTransform flange_T_sensor;
  Eigen::Vector3d world_gravity = Eigen::Vector3d(0, 0, -9.81);
};
// The sensor's motion from the flange state (orientation and accelerations in the base frame).
MotionState motion_from_flange(const FlangeMount& mount, const Eigen::Quaterniond& base_q_flange,
                               bool has_accelerations, const Eigen::Vector3d& linear_acceleration,
                               const Eigen::Vector3d& angular_velocity,
                               const Eigen::Vector3d& angular_acceleration);

// What the sensor reads from the payload alone (no contact, no bias).
Wrench payload_reading(const PayloadBody& payload, const MotionState& motion, bool with_inertia);

struct CompensatorParams {
  Wrench bias = Wrench::Zero();   // initial bias (sensor frame)
  bool bias_given = false;        // an initial bias was configured (the BIASED bit from the start)
  bool payload = false;           // compensate the payload's gravity (and inertia)
  PayloadBody body;               // gripper + object combined
  bool inertia = true;            // use accelerations when the motion has them
  RigidTransform sensor_T_object; // B's frame in the sensor frame (sensor -> gripper -> object)
  bool reading_is_sensor_on_tool = false;  // the sensor reports the opposite sign
};

class Compensator {
 public:
  explicit Compensator(const CompensatorParams& params);

  // The contact wrench of A on B in B's frame about B's origin. `motion` may be null (no
  // gravity known): then the payload is not compensated. ORs BIASED / COMPENSATED into
  // *flags when they apply.
  Wrench contact(const Wrench& reading, const MotionState* motion, int32_t* flags) const;
  // The same, still in the sensor frame about its origin.
  Wrench contact_in_sensor(const Wrench& reading, const MotionState* motion, int32_t* flags) const;
  // The reading a contact wrench (B's frame) produces: the exact inverse of contact().
  Wrench reading_for(const Wrench& contact_b, const MotionState& motion) const;

  // Tare: average the next n readings (taken while nothing touches B) into the bias.
  void start_tare(int samples);
  bool tare_active() const { return tare_target_ > 0; }
  // Returns true when this sample completed the tare (the new bias is in use).
  bool add_tare_sample(const Wrench& reading, const MotionState* motion);

  void set_bias(const Wrench& bias);
  const Wrench& bias() const { return bias_; }
  bool biased() const { return biased_; }
  // SET_PAYLOAD: the whole payload becomes one body of this mass and centre of mass.
  void set_payload(double mass, const Eigen::Vector3d& com);
  const CompensatorParams& params() const { return params_; }

 private:
  Wrench signed_reading(const Wrench& reading) const;
  CompensatorParams params_;
  Wrench bias_;
  bool biased_;
  int tare_target_ = 0;
  int tare_count_ = 0;
  Wrench tare_sum_ = Wrench::Zero();
};

}  // namespace cfid::drivers
