// `cfid ft-calibrate`: a synthetic LCM log of static poses (FT_RAW with noise, bias and a
// known payload; the flange orientation on ROBOT_STATE; moves between the poses; one pose
// where somebody leans on the tool) must give the payload back within 1% of the mass and
// 2 mm of the centre of mass, through the library and through the command line.
#include <catch2/catch.hpp>

#include <cfid/ft_raw_t.hpp>
#include <cfid/robot_state_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>

#include <cstdio>
#include <fstream>
#include <random>

#include "common/atomic_file.h"
#include "drivers/compensation/static_poses.h"
#include "drivers/process/driver_params.h"
#include "tests/support/test_paths.h"

using namespace cfid::drivers;
using Eigen::Vector3d;

namespace {
const double kMass = 0.987;
const Vector3d kCom(0.004, -0.011, 0.067);
const double kBias[6] = {2.1, -1.3, 0.7, 0.04, 0.03, -0.02};

template <typename T>
void write(lcm::LogFile& log, const std::string& channel, int64_t t, const T& msg) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  lcm::LogEvent e;
  e.eventnum = 0;
  e.timestamp = t;
  e.channel = channel;
  e.datalen = static_cast<int32_t>(buf.size());
  e.data = buf.data();
  log.writeEvent(&e);
}

// Returns the log path; the mount is flange -> sensor rotated 45 degrees about z.
std::string make_log(const FlangeMount& mount) {
  const std::string path = "/tmp/cfid-test-ftcal-" + std::to_string(::getpid()) + ".lcmlog";
  lcm::LogFile log(path, "w");
  REQUIRE(log.good());
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(-1, 1);
  int64_t t = 1700000000000000LL;
  Eigen::Quaterniond q_prev = Eigen::Quaterniond::Identity();
  int64_t seq = 0;
  for (int pose = 0; pose < 14; ++pose) {
    const Eigen::Quaterniond q_next(Eigen::AngleAxisd(2.5 * std::abs(u(rng)), Vector3d(u(rng), u(rng), u(rng)).normalized()));
    for (int i = 0; i < 400; ++i) {  // 100 ms moving, then 300 ms still
      const double s = std::min(1.0, i / 100.0);
      const Eigen::Quaterniond q = q_prev.slerp(s, q_next);
      if (i % 2 == 0) {
        cfid::robot_state_t st{};
        st.utime = t;
        st.orientation[0] = q.w();
        st.orientation[1] = q.x();
        st.orientation[2] = q.y();
        st.orientation[3] = q.z();
        write(log, "ROBOT_STATE", t, st);
      }
      const Eigen::Matrix3d R_bs = q.toRotationMatrix() * mount.flange_T_sensor.rotation;
      const Vector3d g = R_bs.transpose() * Vector3d(0, 0, -9.81);
      Vector3d f = kMass * g;
      Vector3d tau = kCom.cross(f);
      if (pose == 5 && i > 150) f.x() += 3.0, tau.y() += 0.2;  // leaned on
      cfid::ft_raw_t r{};
      r.utime = t;
      r.seq = ++seq;
      for (int k = 0; k < 3; ++k) {
        r.force[k] = f[k] + kBias[k] + 0.05 * n(rng);
        r.torque[k] = tau[k] + kBias[k + 3] + 0.002 * n(rng);
      }
      if (i == 300) r.flags = 1;  // a saturated sample: must be skipped
      if (i == 300) r.force[0] = 1e3;
      write(log, "FT_RAW", t, r);
      t += 1000;
    }
    q_prev = q_next;
  }
  return path;
}
}  // namespace

TEST_CASE("static poses from a log give the known payload") {
  FlangeMount mount;
  mount.flange_T_sensor = RigidTransform::from_rpy(Vector3d(0, 0, 0.02), Vector3d(0, 0, M_PI / 4));
  const std::string log = make_log(mount);
  StaticPoseOptions o;
  o.mount = mount;
  const StaticPoseLog poses = read_static_poses(log, o);
  CHECK(poses.poses.size() >= 14);  // the leaned-on pose may split in two
  CHECK(poses.flagged_samples == 14);
  const PayloadEstimate e = identify_payload(poses.poses);
  CHECK(std::abs(e.mass - kMass) / kMass < 0.01);
  CHECK((e.com - kCom).norm() < 0.002);
  CHECK(e.bias[0] == Approx(kBias[0]).margin(0.05));
  CHECK(e.outliers >= 1);

  // The same through `cfid ft-calibrate`, updating a driver config in place.
  const std::string cfg = "/tmp/cfid-test-ftcal-" + std::to_string(::getpid()) + ".yaml";
  cfid::write_file_atomically(cfg,
                              "# my driver\n"
                              "transport: {url: 'slcan:/dev/ttyACM0'}\n"
                              "payload:\n"
                              "  gripper: {mass: 0.1, com: [0, 0, 0]}\n"
                              "gravity:\n"
                              "  source: robot_state\n"
                              "  flange_to_sensor: {translation: [0, 0, 0.02], rpy: [0, 0, 0.7853981633974483]}\n");
  const std::string cmd = cfid::test::bin_dir() + "/cfid ft-calibrate " + log + " --config " + cfg +
                          " --update-config > " + cfg + ".out 2>&1";
  const int rc = std::system(cmd.c_str());
  INFO(cfid::read_file(cfg + ".out"));
  REQUIRE(WEXITSTATUS(rc) == 0);
  const std::string report = cfid::read_file(cfg + ".out");
  CHECK(report.find("outlier") != std::string::npos);
  CHECK(report.find("rms residual") != std::string::npos);
  const DriverParams p = load_driver_params(cfg);
  CHECK(std::abs(p.gripper.mass - kMass) / kMass < 0.01);
  CHECK((p.gripper.com - kCom).norm() < 0.002);
  CHECK(p.gravity_from_robot);  // the rest of the config is kept
  CHECK(cfid::read_file(cfg).rfind("# my driver", 0) == 0);

  // Bad input: a missing log is exit 2 with the path named.
  const int bad = std::system((cfid::test::bin_dir() + "/cfid ft-calibrate /nonexistent.lcmlog > /dev/null 2>&1").c_str());
  CHECK(WEXITSTATUS(bad) == 2);
  std::remove(log.c_str());
  std::remove(cfg.c_str());
  std::remove((cfg + ".out").c_str());
}
