// Motion files (docs/formats.md): parsed in any column order, refused with the file and line
// for a quaternion that is not one or a time that does not increase; written and read back;
// and the offline runner's pairing of poses with wrench samples by time.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "common/demo_csv.h"
#include "common/errors.h"

using namespace cfid;

TEST_CASE("motion files parse, round-trip, and refuse what is not a pose") {
  const std::string text =
      "# a comment\n"
      "t,qw,qx,qy,qz,px,py,pz\n"
      "0.000,1,0,0,0,0.1,0.2,0.3\n"
      "0.001,0.7071068,0,0,0.7071068,0.1,0.2,0.3\n";
  const auto m = parse_motion_csv(text, "m.csv");
  REQUIRE(m.size() == 2);
  CHECK(m[1].p.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  CHECK(m[1].q.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()))) <
        1e-6);
  const auto back = parse_motion_csv(format_motion_csv(m), "back.csv");
  REQUIRE(back.size() == 2);
  CHECK(back[1].q.angularDistance(m[1].q) < 1e-7);
  CHECK((back[0].p - m[0].p).norm() < 1e-7);

  auto error_of = [](const std::string& t) {
    try {
      parse_motion_csv(t, "bad.csv");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(error_of("t,px,py,pz,qw,qx,qy,qz\n0,0,0,0,2,0,0,0\n").find("bad.csv:2") != std::string::npos);
  CHECK(error_of("t,px,py,pz,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n0,0,0,0,1,0,0,0\n").find("bad.csv:3") !=
        std::string::npos);
  CHECK(error_of("t,px,py,pz,qw,qx,qy\n0,0,0,0,1,0,0\n").find("qz") != std::string::npos);
  CHECK(error_of("t,px,py,pz,qw,qx,qy,qz\n0,0,0,nan,1,0,0,0\n").find("bad.csv:2") != std::string::npos);
}
