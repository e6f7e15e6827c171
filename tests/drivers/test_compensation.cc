// Compensation, against cases worked by hand: pure gravity at several orientations
// compensates to zero; a known contact force moves through sensor -> gripper -> object as
// computed on paper; inertia terms of a hand-worked motion; the sign (A on B).
#include <catch2/catch.hpp>

#include <cmath>

#include "drivers/compensation/compensator.h"
#include "drivers/compensation/frames.h"
#include "drivers/sensor/wrench_flags.h"

using namespace cfid::drivers;
using cfid::Wrench;
using Eigen::Vector3d;

namespace {
const double kPi = 3.14159265358979323846;
Wrench w6(double a, double b, double c, double d, double e, double f) {
  Wrench w;
  w << a, b, c, d, e, f;
  return w;
}
void check_near(const Wrench& got, const Wrench& want, double tol) {
  INFO("got  " << got.transpose() << "\nwant " << want.transpose());
  CHECK((got - want).cwiseAbs().maxCoeff() < tol);
}
void check_near(const Vector3d& got, const Vector3d& want, double tol) {
  INFO("got  " << got.transpose() << "\nwant " << want.transpose());
  CHECK((got - want).cwiseAbs().maxCoeff() < tol);
}
Eigen::Quaterniond about(const Vector3d& axis, double deg) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * kPi / 180, axis.normalized()));
}
}  // namespace

TEST_CASE("gravity in the sensor frame for hand-worked flange orientations") {
  FlangeMount mount;  // sensor = flange, gravity -z in the base
  const Vector3d none = Vector3d::Zero();
  // R^T (0, 0, -g): identity; Rx(90) -> (0, -g, 0); Ry(90) -> (g, 0, 0); Rx(180) -> (0, 0, g)
  check_near(motion_from_flange(mount, Eigen::Quaterniond::Identity(), false, none, none, none).gravity,
             Vector3d(0, 0, -9.81), 1e-12);
  check_near(motion_from_flange(mount, about(Vector3d::UnitX(), 90), false, none, none, none).gravity,
             Vector3d(0, -9.81, 0), 1e-12);
  check_near(motion_from_flange(mount, about(Vector3d::UnitY(), 90), false, none, none, none).gravity,
             Vector3d(9.81, 0, 0), 1e-12);
  check_near(motion_from_flange(mount, about(Vector3d::UnitX(), 180), false, none, none, none).gravity,
             Vector3d(0, 0, 9.81), 1e-12);
  // A sensor mounted upside down on a level flange sees gravity along its +z.
  mount.flange_T_sensor = RigidTransform::from_rpy(Vector3d(0, 0, 0.02), Vector3d(kPi, 0, 0));
  check_near(motion_from_flange(mount, Eigen::Quaterniond::Identity(), false, none, none, none).gravity,
             Vector3d(0, 0, 9.81), 1e-12);
}

TEST_CASE("pure gravity at several orientations compensates to zero") {
  CompensatorParams p;
  p.payload = true;
  PayloadBody gripper{0.6, Vector3d(0.01, -0.02, 0.05), Eigen::Matrix3d::Zero()};
  PayloadBody object{0.2, Vector3d(0.0, 0.0, 0.15), Eigen::Matrix3d::Zero()};
  p.body = combine(gripper, object);
  // combined by hand: m 0.8, c = (0.6 (0.01,-0.02,0.05) + 0.2 (0,0,0.15)) / 0.8
  CHECK(p.body.mass == Approx(0.8));
  check_near(p.body.com, Vector3d(0.0075, -0.015, 0.075), 1e-12);
  const Wrench bias = w6(0.3, -0.2, 1.1, 0.01, 0.02, -0.005);
  p.bias = bias;
  p.bias_given = true;
  p.sensor_T_object = RigidTransform::from_rpy(Vector3d(0.01, 0.02, 0.1), Vector3d(0.1, -0.2, 0.3));
  Compensator comp(p);
  FlangeMount mount;
  mount.flange_T_sensor = RigidTransform::from_rpy(Vector3d(0, 0, 0.03), Vector3d(0, 0, kPi / 4));
  const Vector3d none = Vector3d::Zero();
  const Eigen::Quaterniond orientations[] = {
      Eigen::Quaterniond::Identity(), about(Vector3d::UnitX(), 90), about(Vector3d::UnitY(), -60),
      about(Vector3d(1, 1, 0), 135), about(Vector3d(0.2, -0.5, 1), 200), about(Vector3d::UnitX(), 180)};
  for (const auto& q : orientations) {
    // The reading from physics, built here: f = m g_s, t = c x f, g_s = R_bs^T g_world.
    const Eigen::Matrix3d R_bs = q.toRotationMatrix() * mount.flange_T_sensor.rotation;
    const Vector3d g_s = R_bs.transpose() * Vector3d(0, 0, -9.81);
    Wrench reading;
    reading.head<3>() = 0.6 * g_s + 0.2 * g_s;
    reading.tail<3>() = Vector3d(0.01, -0.02, 0.05).cross(0.6 * g_s) + Vector3d(0, 0, 0.15).cross(0.2 * g_s);
    reading += bias;
    const MotionState m = motion_from_flange(mount, q, false, none, none, none);
    int32_t flags = 0;
    check_near(comp.contact(reading, &m, &flags), Wrench::Zero(), 1e-12);
    CHECK(flags == (flags::kBiased | flags::kCompensated));
    // Without gravity known, the payload stays in (and the flag says so).
    flags = 0;
    CHECK(comp.contact(reading, nullptr, &flags).head<3>().norm() > 7);
    CHECK(flags == flags::kBiased);
  }
}

TEST_CASE("a known contact force moves through the frames as computed by hand") {
  CompensatorParams p;
  // sensor -> gripper: up 5 cm, turned 90 degrees about z; gripper -> object: 10 cm along x.
  const RigidTransform s_T_g = RigidTransform::from_rpy(Vector3d(0, 0, 0.05), Vector3d(0, 0, kPi / 2));
  const RigidTransform g_T_o = RigidTransform::from_rpy(Vector3d(0.1, 0, 0), Vector3d(0, 0, 0));
  p.sensor_T_object = s_T_g * g_T_o;
  // By hand: R = Rz(90), B's origin in S = (0, 0, 0.05) + Rz(90) (0.1, 0, 0) = (0, 0.1, 0.05).
  check_near(p.sensor_T_object.translation, Vector3d(0, 0.1, 0.05), 1e-12);
  Compensator comp(p);
  int32_t flags = 0;
  // f_B = (1, 0, 0) at B's origin -> f_S = Rz(90) f_B = (0, 1, 0); t_S = p x f_S = (-0.05, 0, 0).
  check_near(comp.contact(w6(0, 1, 0, -0.05, 0, 0), nullptr, &flags), w6(1, 0, 0, 0, 0, 0), 1e-12);
  CHECK(flags == 0);
  // A pure torque about S's z is the same torque about B's z (Rz leaves z alone).
  check_near(comp.contact(w6(0, 0, 0, 0, 0, 0.2), nullptr, nullptr), w6(0, 0, 0, 0, 0, 0.2), 1e-12);
  // f_S = (0, 0, 2) through S's origin: in B, f = (0, 0, 2); torque about B's origin is
  // (-p) x f_S = (0, -0.1, -0.05) x (0, 0, 2) = (-0.2, 0, 0) in S, and R^T (-0.2, 0, 0) = (0, 0.2, 0).
  check_near(comp.contact(w6(0, 0, 2, 0, 0, 0), nullptr, nullptr), w6(0, 0, 2, 0, 0.2, 0), 1e-12);
  // reading_for inverts contact for any wrench.
  const Wrench c = w6(1.5, -2, 3, 0.1, -0.2, 0.05);
  MotionState m;
  check_near(comp.contact(comp.reading_for(c, m), &m, nullptr), c, 1e-12);
  // The 6x6 matrix agrees with the function.
  check_near(Wrench(wrench_transform_matrix(p.sensor_T_object) * c), wrench_to_child(p.sensor_T_object, c), 1e-12);
  check_near(wrench_to_parent(p.sensor_T_object, wrench_to_child(p.sensor_T_object, c)), c, 1e-12);
}

TEST_CASE("sign: the wrench A exerts on B") {
  // Sensor above B, its z axis pointing down towards B: gravity (0, 0, +9.81) in S.
  // B (with the gripper, 0.5 kg at 4 cm below the sensor) pressed down on a table with 5 N:
  // the table pushes B up, i.e. along -z of S. The sensor (load on sensor) reads the
  // payload's weight plus the contact: f_z = 0.5 * 9.81 - 5.
  CompensatorParams p;
  p.payload = true;
  p.body.mass = 0.5;
  p.body.com = Vector3d(0, 0, 0.04);
  p.sensor_T_object = RigidTransform::from_rpy(Vector3d(0, 0, 0.04), Vector3d::Zero());
  MotionState m;
  m.gravity = Vector3d(0, 0, 9.81);
  Compensator load_on_sensor(p);
  check_near(load_on_sensor.contact(w6(0, 0, 0.5 * 9.81 - 5, 0, 0, 0), &m, nullptr), w6(0, 0, -5, 0, 0, 0), 1e-12);
  p.reading_is_sensor_on_tool = true;  // a sensor that reports the opposite sign
  Compensator sensor_on_tool(p);
  check_near(sensor_on_tool.contact(w6(0, 0, 5 - 0.5 * 9.81, 0, 0, 0), &m, nullptr), w6(0, 0, -5, 0, 0, 0), 1e-12);
}

TEST_CASE("inertia terms of a hand-worked motion") {
  // m 0.5 kg, c = (0.1, 0, 0), I = diag(0.01); w = (0, 0, 3), alpha = (0, 0, 2), a_S = 0.
  // a_c = alpha x c + w x (w x c) = (0, 0.2, 0) + (-0.9, 0, 0) = (-0.9, 0.2, 0)
  // f = m (g - a_c) = 0.5 (0.9, -0.2, -9.81) = (0.45, -0.1, -4.905)
  // c x f = (0, 0.4905, -0.01); I alpha + w x I w = (0, 0, 0.02) -> t = (0, 0.4905, -0.03)
  PayloadBody b;
  b.mass = 0.5;
  b.com = Vector3d(0.1, 0, 0);
  b.inertia = 0.01 * Eigen::Matrix3d::Identity();
  MotionState m;
  m.has_accelerations = true;
  m.angular_velocity = Vector3d(0, 0, 3);
  m.angular_acceleration = Vector3d(0, 0, 2);
  check_near(payload_reading(b, m, true), w6(0.45, -0.1, -4.905, 0, 0.4905, -0.03), 1e-12);
  // Without inertia compensation only gravity remains.
  check_near(payload_reading(b, m, false), w6(0, 0, -4.905, 0, 0.4905, 0), 1e-12);
  // A linear acceleration of the flange (2 m/s^2 along x, level): f = m (g - a).
  FlangeMount mount;
  const MotionState lin = motion_from_flange(mount, Eigen::Quaterniond::Identity(), true, Vector3d(2, 0, 0),
                                             Vector3d::Zero(), Vector3d::Zero());
  check_near(payload_reading(b, lin, true).head<3>(), Vector3d(-1.0, 0, -4.905), 1e-12);
  // A sensor 0.2 m out along the flange's x, flange spinning at 3 rad/s about z: the sensor's
  // origin accelerates centripetally, w x (w x r) = (-1.8, 0, 0).
  mount.flange_T_sensor = RigidTransform::from_rpy(Vector3d(0.2, 0, 0), Vector3d::Zero());
  const MotionState spin = motion_from_flange(mount, Eigen::Quaterniond::Identity(), true, Vector3d::Zero(),
                                              Vector3d(0, 0, 3), Vector3d::Zero());
  check_near(spin.linear_acceleration, Vector3d(-1.8, 0, 0), 1e-12);
}

TEST_CASE("tare averages the free readings into the bias, payload removed") {
  CompensatorParams p;
  p.payload = true;
  p.body.mass = 1.0;
  p.body.com = Vector3d(0, 0, 0.1);
  Compensator comp(p);
  CHECK(!comp.biased());
  MotionState m;
  m.gravity = Vector3d(0, -9.81, 0);
  const Wrench bias = w6(0.5, 0.25, -1, 0.01, 0, 0.02);
  const Wrench payload = w6(0, -9.81, 0, 0.981, 0, 0);  // c x f = (0,0,0.1) x (0,-9.81,0)
  comp.start_tare(4);
  const double noise[4] = {0.01, -0.01, 0.02, -0.02};
  for (int i = 0; i < 4; ++i) {
    Wrench r = bias + payload + Wrench::Constant(noise[i]);
    CHECK(comp.add_tare_sample(r, &m) == (i == 3));
  }
  CHECK(comp.biased());
  check_near(comp.bias(), bias, 1e-12);
  CHECK(!comp.tare_active());
  CHECK(!comp.add_tare_sample(bias, &m));
  comp.start_tare(2);
  CHECK(!comp.add_tare_sample(bias, nullptr));  // gravity unknown: not counted
  CHECK(comp.tare_active());
}
