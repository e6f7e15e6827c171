// Payload identification (Ceres, robust loss) on noisy synthetic static poses with a known
// payload: within 1% of the mass and 2 mm of the centre of mass, outliers included.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <random>

#include "common/errors.h"
#include "drivers/compensation/payload_identification.h"

using namespace cfid::drivers;
using Eigen::Vector3d;

namespace {
struct Truth {
  double mass = 1.234;
  Vector3d com = Vector3d(0.012, -0.034, 0.056);
  cfid::Wrench bias = (cfid::Wrench() << 1.5, -0.8, 3.2, 0.05, -0.03, 0.02).finished();
};

std::vector<StaticPose> synthetic(const Truth& t, int n, double sf, double st, int outliers, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<StaticPose> poses;
  for (int i = 0; i < n; ++i) {
    Vector3d axis(u(rng), u(rng), u(rng));
    const Eigen::Matrix3d R = Eigen::AngleAxisd(3.0 * u(rng), axis.normalized()).toRotationMatrix();
    StaticPose p;
    p.gravity = R.transpose() * Vector3d(0, 0, -9.81);
    const Vector3d f = t.mass * p.gravity;
    p.reading.head<3>() = f + t.bias.head<3>();
    p.reading.tail<3>() = t.com.cross(f) + t.bias.tail<3>();
    for (int k = 0; k < 3; ++k) p.reading[k] += sf * noise(rng);
    for (int k = 3; k < 6; ++k) p.reading[k] += st * noise(rng);
    if (i < outliers) {  // somebody leaned on the tool at these poses
      p.reading[0] += 4.0;
      p.reading[4] += 0.3;
    }
    poses.push_back(p);
  }
  return poses;
}
}  // namespace

TEST_CASE("a known payload is recovered from noisy poses, outliers included") {
  const Truth t;
  for (unsigned seed : {1u, 2u, 3u}) {
    INFO("seed " << seed);
    const auto poses = synthetic(t, 30, 0.05, 0.002, 3, seed);
    const PayloadEstimate e = identify_payload(poses);
    CHECK(std::abs(e.mass - t.mass) / t.mass < 0.01);
    CHECK((e.com - t.com).norm() < 0.002);
    CHECK((e.bias.head<3>() - t.bias.head<3>()).norm() < 0.1);
    CHECK((e.bias.tail<3>() - t.bias.tail<3>()).norm() < 0.005);
    CHECK(e.residuals.size() == 30);
    CHECK(e.outliers >= 3);
    // The three bad poses carry the biggest residuals.
    for (int i = 3; i < 30; ++i) CHECK(e.residuals[i].head<3>().norm() < e.residuals[0].head<3>().norm());
  }
}

TEST_CASE("noise-free poses give the payload exactly") {
  const Truth t;
  const PayloadEstimate e = identify_payload(synthetic(t, 6, 0, 0, 0, 7));
  CHECK(e.mass == Approx(t.mass).epsilon(1e-9));
  CHECK((e.com - t.com).norm() < 1e-9);
  CHECK(e.rms_force < 1e-9);
}

TEST_CASE("poses that cannot determine the payload are refused") {
  const Truth t;
  CHECK_THROWS_AS(identify_payload(synthetic(t, 2, 0.05, 0.002, 0, 1)), cfid::InputError);
  // every pose the same orientation
  auto same = synthetic(t, 1, 0, 0, 0, 1);
  std::vector<StaticPose> poses(10, same[0]);
  CHECK_THROWS_AS(identify_payload(poses), cfid::InputError);
}
