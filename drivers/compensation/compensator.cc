#include "drivers/compensation/compensator.h"

#include "common/errors.h"
#include "drivers/sensor/wrench_flags.h"

namespace cfid::drivers {


PayloadBody combine(const PayloadBody& a, const PayloadBody& b) {
  PayloadBody r;
  r.mass = a.mass + b.mass;
  if (r.mass <= 0) return r;
  r.com = (a.mass * a.com + b.mass * b.com) / r.mass;
  // Parallel axis: I_about_new = I_c + m (|d|^2 E - d d^T), d = c - new_com.
  auto shifted = [&](const PayloadBody& p) {
    const Eigen::Vector3d d = p.com - r.com;
    return Eigen::Matrix3d(p.inertia + p.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  r.inertia = shifted(a) + shifted(b);
  return r;
}

MotionState motion_from_flange(const FlangeMount& mount, const Eigen::Quaterniond& base_q_flange,
                               bool has_acc, const Eigen::Vector3d& lin, const Eigen::Vector3d& omega,
                               const Eigen::Vector3d& alpha) {
  MotionState m;
  const Eigen::Matrix3d R_bf = base_q_flange.normalized().toRotationMatrix();
  const Eigen::Matrix3d R_bs = R_bf * mount.flange_T_sensor.rotation;
  m.gravity = R_bs.transpose() * mount.world_gravity;
  m.has_accelerations = has_acc;
  if (has_acc) {
    // The sensor's origin is offset r from the flange: a_S = a_F + alpha x r + w x (w x r).
    const Eigen::Vector3d r = R_bf * mount.flange_T_sensor.translation;
    const Eigen::Vector3d a_s = lin + alpha.cross(r) + omega.cross(omega.cross(r));
    m.linear_acceleration = R_bs.transpose() * a_s;
    m.angular_velocity = R_bs.transpose() * omega;
    m.angular_acceleration = R_bs.transpose() * alpha;
  }
  return m;
}

Wrench payload_reading(const PayloadBody& p, const MotionState& m, bool with_inertia) {
  Eigen::Vector3d effective = m.gravity;  // g - a_c
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();
  if (with_inertia && m.has_accelerations) {
    const Eigen::Vector3d& w = m.angular_velocity;
    const Eigen::Vector3d& al = m.angular_acceleration;
    const Eigen::Vector3d a_c = m.linear_acceleration + al.cross(p.com) + w.cross(w.cross(p.com));
    effective -= a_c;
    euler = p.inertia * al + w.cross(p.inertia * w);
  }
  Wrench r;
  r.head<3>() = p.mass * effective;
  r.tail<3>() = p.com.cross(r.head<3>()) - euler;
  return r;
}

Compensator::Compensator(const CompensatorParams& params)
    : params_(params), bias_(params.bias), biased_(params.bias_given) {
  if (params_.payload && !(params_.body.mass >= 0)) throw InputError("payload mass must be >= 0");
}

Wrench Compensator::signed_reading(const Wrench& reading) const {
  return params_.reading_is_sensor_on_tool ? Wrench(-reading) : reading;
}

Wrench Compensator::contact_in_sensor(const Wrench& reading, const MotionState* motion,
                                      int32_t* flags) const {
  Wrench w = signed_reading(reading) - bias_;
  if (biased_ && flags) *flags |= flags::kBiased;
  if (params_.payload && motion) {
    w -= payload_reading(params_.body, *motion, params_.inertia);
    if (flags) *flags |= flags::kCompensated;
  }
  return w;
}

Wrench Compensator::contact(const Wrench& reading, const MotionState* motion, int32_t* flags) const {
  return wrench_to_child(params_.sensor_T_object, contact_in_sensor(reading, motion, flags));
}

Wrench Compensator::reading_for(const Wrench& contact_b, const MotionState& motion) const {
  Wrench s = wrench_to_parent(params_.sensor_T_object, contact_b);
  if (params_.payload) s += payload_reading(params_.body, motion, params_.inertia);
  s += bias_;
  return params_.reading_is_sensor_on_tool ? Wrench(-s) : s;
}

void Compensator::start_tare(int samples) {
  if (samples < 1) throw InputError("tare: the number of samples must be >= 1");
  tare_target_ = samples;
  tare_count_ = 0;
  tare_sum_.setZero();
}

bool Compensator::add_tare_sample(const Wrench& reading, const MotionState* motion) {
  if (tare_target_ <= 0) return false;
  if (params_.payload && !motion) return false;  // gravity unknown: this sample cannot tare
  Wrench w = signed_reading(reading);
  if (params_.payload) w -= payload_reading(params_.body, *motion, params_.inertia);
  tare_sum_ += w;
  if (++tare_count_ < tare_target_) return false;
  bias_ = tare_sum_ / tare_count_;
  biased_ = true;
  tare_target_ = 0;
  return true;
}

void Compensator::set_bias(const Wrench& bias) {
  bias_ = bias;
  biased_ = true;
}

void Compensator::set_payload(double mass, const Eigen::Vector3d& com) {
  if (!(mass >= 0) || !com.allFinite()) throw InputError("SET_PAYLOAD: mass must be >= 0 and finite");
  params_.body = PayloadBody{};
  params_.body.mass = mass;
  params_.body.com = com;
  params_.payload = true;
}

}  // namespace cfid::drivers
