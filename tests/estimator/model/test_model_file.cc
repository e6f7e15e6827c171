// Model files: round trip, content hash, and refusal of truncated, corrupt, wrong-version files.
#include <catch2/catch.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <unistd.h>

#include "common/errors.h"
#include "common/sha256.h"
#include "estimator/model/model_file.h"
#include "estimator/model/cone_facets.h"
#include "estimator/model/model_show.h"
#include "estimator/model/wrench_space.h"

using namespace cfid::model;

namespace {

// A small hand-made 2D model: two CFs, one edge, a pose each.
Model tiny_model() {
  Model m;
  m.task.name = "tiny";
  m.task.dim = 2;
  m.task.a.polygon = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.task.b.polygon = {{-0.1, -0.1}, {0.1, -0.1}, {0.1, 0.1}, {-0.1, 0.1}};
  m.task.friction = 0.3;
  m.task.contact_uncertainty = {0.002, 0.002, 0};
  m.task.contact_tolerance = 5e-4;
  m.task.x = {0, 1};
  m.task.goal = "B.e0/A.e2";
  for (int i = 0; i < 2; ++i) {
    ContactFormation cf;
    cf.name = i == 0 ? "B.v0/A.e2" : "B.e0/A.e2";
    cf.contacts = {cf.name};
    cf.neighbours = {1 - i};
    cf.phi_res = 0.3 + i;
    PoseSample p;
    p.pose << 0.5, 0.1, 0.2 * i, 0, 0, 0, 0;
    ContactPoint c;
    c.point = {-0.1, -0.1, 0};
    c.normal = {0, 1, 0};
    c.principal = 0;
    p.contacts = {c};
    p.cone.generators = Eigen::MatrixXd::Random(3, 2);
    p.cone.facets = Eigen::MatrixXd::Random(2, 3);
    p.cone.complement = Eigen::MatrixXd::Random(1, 3);
    cf.poses = {p, p};
    cf.poses[0].neighbours = {1};
    cf.poses[1].neighbours = {0};
    cf.resulting_cone = p.cone;
    m.cfs.push_back(cf);
  }
  m.gamma_f = Eigen::MatrixXd::Identity(2, 2);
  m.gamma = Eigen::MatrixXd::Identity(2, 2);
  m.gamma(0, 1) = 0.25;
  m.gamma(1, 0) = 0.5;
  m.gamma_iou = Eigen::MatrixXd::Identity(2, 2);
  return m;
}

void expect_refused(const std::string& bytes, const std::string& what) {
  try {
    decode_model_file(bytes, "m.cfm");
    FAIL("accepted a " << what << " model file");
  } catch (const cfid::InputError& e) {
    INFO(e.what());
    CHECK(std::string(e.what()).find("m.cfm") == 0);
  }
}

}  // namespace

TEST_CASE("a model survives encode and decode unchanged") {
  Model m = tiny_model();
  const std::string bytes = encode_model_file(m);
  Model back = decode_model_file(bytes, "m.cfm");
  CHECK(back.hash == m.hash);
  // Serialising the decoded model gives the same bytes: every field came back.
  CHECK(serialize_model_payload(back) == serialize_model_payload(m));
  REQUIRE(back.n_cf() == 2);
  CHECK(back.cfs[1].name == "B.e0/A.e2");
  CHECK(back.cfs[0].poses[0].cone.generators.isApprox(m.cfs[0].poses[0].cone.generators));
  CHECK(back.gamma(1, 0) == 0.5);
  CHECK(back.task.goal == "B.e0/A.e2");
}

TEST_CASE("the content hash is SHA-256 of the payload and follows the content") {
  Model m = tiny_model();
  encode_model_file(m);
  CHECK(m.hash == cfid::sha256_hex(serialize_model_payload(m)));
  CHECK(m.hash.size() == 64);
  Model other = tiny_model();
  other.task.friction = 0.31;
  encode_model_file(other);
  CHECK(other.hash != m.hash);
}

TEST_CASE("truncated, corrupt, wrong-version and foreign files are refused") {
  Model m = tiny_model();
  const std::string bytes = encode_model_file(m);
  expect_refused("", "empty");
  expect_refused(bytes.substr(0, 20), "header-truncated");
  expect_refused(bytes.substr(0, bytes.size() - 1), "truncated");
  std::string flipped = bytes;
  flipped[bytes.size() - 10] ^= 0x40;
  expect_refused(flipped, "corrupt");
  std::string version = bytes;
  version[8] = 99;
  expect_refused(version, "wrong-version");
  std::string magic = bytes;
  magic[0] = 'X';
  expect_refused(magic, "foreign");
  expect_refused(bytes + "x", "padded");
  // Every truncation point fails cleanly (no crash, no huge allocation).
  for (size_t n = 0; n < bytes.size(); n += 7) expect_refused(bytes.substr(0, n), "cut");
}

TEST_CASE("save_model writes a file that load_model reads") {
  Model m = tiny_model();
  char path[] = "/tmp/cfid_model_test_XXXXXX";
  int fd = mkstemp(path);
  REQUIRE(fd >= 0);
  close(fd);
  save_model(m, path);
  Model back = load_model(path);
  CHECK(back.hash == m.hash);
  std::remove(path);
  CHECK_THROWS_AS(load_model("/nonexistent/model.cfm"), cfid::InputError);
}

TEST_CASE("model_json is valid JSON with CFs in index order and the matrices") {
  Model m = tiny_model();
  encode_model_file(m);
  YAML::Node j = YAML::Load(model_json(m));  // JSON is YAML: an independent parser
  CHECK(j["hash"].as<std::string>() == m.hash);
  REQUIRE(j["cfs"].size() == 2);
  CHECK(j["cfs"][0]["name"].as<std::string>() == "B.v0/A.e2");
  CHECK(j["cfs"][1]["neighbours"][0].as<int>() == 0);
  CHECK(j["gamma"][1][0].as<double>() == Approx(0.5));
  CHECK(j["gamma"][0][1].as<double>() == Approx(0.25));
  const std::string dot = model_dot(m);
  CHECK(dot.find("cf0 -- cf1") != std::string::npos);
}

namespace {

// A 3D model whose pose cones are built from contacts (the builder's pose_wrench_cone): a
// vertex on a floor, a tilted edge, a face patch.
Model built_3d_model() {
  Model m;
  m.task.name = "built3d";
  m.task.dim = 3;
  m.task.friction = 0.4;
  m.task.cone_sides = 60;
  m.task.contact_uncertainty = {0.002, 0.002, 0.002};
  m.task.contact_tolerance = 5e-4;
  m.task.x = m.task.y = m.task.z = {0, 0.2};
  const std::vector<std::vector<ContactPoint>> sets = [] {
    auto c = [](Eigen::Vector3d p, Eigen::Vector3d n, int principal) {
      ContactPoint cp;
      cp.point = p;
      cp.normal = n.normalized();
      cp.principal = principal;
      return cp;
    };
    return std::vector<std::vector<ContactPoint>>{
        {c({-0.03, -0.02, -0.01}, {0.1, 0.05, 1}, 0)},
        {c({-0.03, -0.02, -0.01}, {0.2, -0.1, 1}, 0), c({0.03, -0.02, -0.01}, {0.2, -0.1, 1}, 0),
         c({-0.03, 0.02, 0.01}, {1, 0.1, 0.05}, 1)},
        {c({-0.03, -0.02, -0.01}, {0, 0, 1}, 0), c({0.03, -0.02, -0.01}, {0, 0, 1}, 0),
         c({0.03, 0.02, -0.01}, {0, 0, 1}, 0), c({-0.03, 0.02, -0.01}, {0, 0, 1}, 0),
         c({-0.03, 0.0, 0.0}, {1, 0, 0}, 1), c({0.0, -0.02, 0.0}, {0, 1, 0}, 2)}};
  }();
  ContactFormation cf;
  cf.name = "cf";
  cf.contacts = {"B.v0/A.f6", "B.v1/A.f7", "B.v2/A.f8"};
  for (const auto& contacts : sets) {
    PoseSample p;
    p.pose << 0.1, 0.1, 0.1, 1, 0, 0, 0;
    p.contacts = contacts;
    p.cone = pose_wrench_cone(contacts, m.task);
    cf.poses.push_back(p);
  }
  cf.resulting_cone = cf.poses[0].cone;
  m.cfs = {cf};
  m.gamma_f = m.gamma = m.gamma_iou = Eigen::MatrixXd::Identity(1, 1);
  return m;
}

}  // namespace

TEST_CASE("built pose cones are stored as facet supports and load with the same numbers") {
  Model m = built_3d_model();
  const std::string bytes = encode_model_file(m);
  const Model back = decode_model_file(bytes, "m.cfm");
  REQUIRE(back.cfs.size() == 1);
  for (size_t i = 0; i < m.cfs[0].poses.size(); ++i) {
    const WrenchCone& a = m.cfs[0].poses[i].cone;
    const WrenchCone& b = back.cfs[0].poses[i].cone;
    REQUIRE(a.facet_support.cols() == a.facets.rows());  // every facet has a support
    REQUIRE(b.facets.rows() == a.facets.rows());
    CHECK((b.generators.array() == a.generators.array()).all());
    CHECK((b.facets.array() == a.facets.array()).all());
    CHECK((b.complement.array() == a.complement.array()).all());
    // A second method: the restored facets are the facet form of the circumscribed generators
    // (what they were computed from), by NNLS distance on random wrenches.
    WrenchSpaceParams params;
    WrenchCone outer;
    outer.generators = facet_source_generators(m.cfs[0].poses[i].contacts, m.task, params);
    CHECK((b.facets * outer.generators).maxCoeff() <= 1e-9);
    std::srand(7);
    int inside = 0;
    for (int k = 0; k < 400; ++k) {
      // Half inside (a positive combination of the generators), half anywhere.
      Eigen::VectorXd w = Eigen::VectorXd::Random(6);
      if (k % 2 == 0)
        w = outer.generators * Eigen::VectorXd::Random(outer.generators.cols()).cwiseAbs();
      const double d = cone_distance(outer, w) / w.norm();
      if (d < 1e-7 || d > 1e-5) {  // away from the boundary (rounding either way)
        CHECK(facets_contain(b, w, 1e-6) == (d < 1e-7));
        inside += d < 1e-7;
      }
    }
    CHECK(inside > 0);
  }
  CHECK(serialize_model_payload(back) == serialize_model_payload(m));
  // The generators and facets as numbers would be several times the whole file.
  size_t numbers = 0;
  for (const auto& p : m.cfs[0].poses) numbers += 8 * (p.cone.generators.size() + p.cone.facets.size());
  CHECK(3 * bytes.size() < numbers);
  // Without a support the facets are stored as they are, and come back so.
  Model explicit_facets = m;
  for (auto& p : explicit_facets.cfs[0].poses) p.cone.facet_support.resize(0, 0);
  const Model e = decode_model_file(encode_model_file(explicit_facets), "e.cfm");
  CHECK((e.cfs[0].poses[2].cone.facets.array() == m.cfs[0].poses[2].cone.facets.array()).all());
  CHECK((e.cfs[0].poses[2].cone.generators.array() == m.cfs[0].poses[2].cone.generators.array()).all());
}

TEST_CASE("a model file of an older format version is refused with a rebuild hint") {
  Model m = tiny_model();
  std::string bytes = encode_model_file(m);
  bytes[8] = 1;  // version 1, little-endian u32 after the magic
  bytes[9] = bytes[10] = bytes[11] = 0;
  try {
    decode_model_file(bytes, "old.cfm");
    FAIL("accepted a version 1 file");
  } catch (const cfid::InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("old.cfm") == 0);
    CHECK(what.find("version 1") != std::string::npos);
    CHECK(what.find("cfid model build") != std::string::npos);
  }
}

TEST_CASE("a facet support that does not fit the contacts is refused") {
  Model m = built_3d_model();
  m.cfs[0].poses[0].cone.facet_support(0, 0) = 200;  // beyond the vertex contact's 8 generators
  const std::string bytes = encode_model_file(m);
  CHECK_THROWS_AS(decode_model_file(bytes, "bad.cfm"), cfid::InputError);
}
