#include "estimator/model/model_file.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "common/atomic_file.h"
#include "common/demand.h"
#include "common/errors.h"
#include "common/sha256.h"
#include "estimator/model/wrench_space.h"

namespace cfid::model {

namespace {

constexpr char kMagic[8] = {'C', 'F', 'I', 'D', 'M', 'D', 'L', '\0'};
constexpr uint32_t kByteOrderMark = 0x01020304u;
constexpr size_t kHeaderSize = 8 + 4 + 4 + 8 + 32;

// Little-endian writer of the payload.
class Writer {
 public:
  void u8(uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void u32(uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(static_cast<uint8_t>(v >> (8 * i)));
  }
  void u64(uint64_t v) {
    for (int i = 0; i < 8; ++i) u8(static_cast<uint8_t>(v >> (8 * i)));
  }
  void i32(int32_t v) { u32(static_cast<uint32_t>(v)); }
  void f64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, 8);
    u64(bits);
  }
  void str(const std::string& s) {
    u32(static_cast<uint32_t>(s.size()));
    out_.append(s);
  }
  void matrix(const Eigen::MatrixXd& m) {
    u32(static_cast<uint32_t>(m.rows()));
    u32(static_cast<uint32_t>(m.cols()));
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      for (Eigen::Index r = 0; r < m.rows(); ++r) f64(m(r, c));
  }
  void vec3(const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) f64(v[i]);
  }
  void ints(const std::vector<int>& v) {
    u32(static_cast<uint32_t>(v.size()));
    for (int x : v) i32(x);
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

// Bounds-checked reader: every count is checked against the bytes left, so a corrupt file
// cannot make it allocate absurd amounts or read past the end.
class Reader {
 public:
  Reader(const std::string& data, size_t offset, const std::string& name)
      : data_(data), pos_(offset), name_(name) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(name_ + ": corrupt model file at byte " + std::to_string(pos_) + ": " + what);
  }
  void need(size_t n) const {
    if (data_.size() - pos_ < n) fail("truncated (needs " + std::to_string(n) + " more bytes)");
  }
  uint8_t u8() {
    need(1);
    return static_cast<uint8_t>(data_[pos_++]);
  }
  uint32_t u32() {
    need(4);
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(static_cast<uint8_t>(data_[pos_ + i])) << (8 * i);
    pos_ += 4;
    return v;
  }
  uint64_t u64() {
    need(8);
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(data_[pos_ + i])) << (8 * i);
    pos_ += 8;
    return v;
  }
  int32_t i32() { return static_cast<int32_t>(u32()); }
  double f64() {
    uint64_t bits = u64();
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
  double finite() {
    double v = f64();
    if (!std::isfinite(v)) fail("non-finite number");
    return v;
  }
  // A count of items each at least `min_item_bytes` long.
  uint32_t count(size_t min_item_bytes) {
    uint32_t n = u32();
    if (min_item_bytes > 0 && n > (data_.size() - pos_) / min_item_bytes) fail("count " + std::to_string(n) + " exceeds the file");
    return n;
  }
  std::string str() {
    uint32_t n = count(1);
    std::string s = data_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  Eigen::MatrixXd matrix(uint32_t max_rows = 6) {
    uint32_t rows = u32(), cols = u32();
    if (rows > max_rows) fail("matrix with " + std::to_string(rows) + " rows");
    if (rows > 0 && cols > (data_.size() - pos_) / (8 * rows)) fail("matrix exceeds the file");
    Eigen::MatrixXd m(rows, cols);
    for (uint32_t c = 0; c < cols; ++c)
      for (uint32_t r = 0; r < rows; ++r) m(r, c) = finite();
    return m;
  }
  Eigen::Vector3d vec3() {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = finite();
    return v;
  }
  std::vector<int> ints() {
    uint32_t n = count(4);
    std::vector<int> v(n);
    for (auto& x : v) x = i32();
    return v;
  }
  size_t pos() const { return pos_; }
  size_t left() const { return data_.size() - pos_; }

 private:
  const std::string& data_;
  size_t pos_;
  const std::string& name_;
};

void write_range(Writer& w, const Range& r) {
  w.f64(r.lo);
  w.f64(r.hi);
}
Range read_range(Reader& r) {
  Range out;
  out.lo = r.finite();
  out.hi = r.finite();
  return out;
}

void write_body(Writer& w, const Body& b) {
  w.str(b.name);
  w.u32(static_cast<uint32_t>(b.polygon.size()));
  for (const auto& p : b.polygon) {
    w.f64(p.x());
    w.f64(p.y());
  }
  w.u32(static_cast<uint32_t>(b.polyhedron.vertices.size()));
  for (const auto& v : b.polyhedron.vertices) w.vec3(v);
  w.u32(static_cast<uint32_t>(b.polyhedron.faces.size()));
  for (const auto& f : b.polyhedron.faces) w.ints(f);
}
Body read_body(Reader& r) {
  Body b;
  b.name = r.str();
  uint32_t n = r.count(16);
  for (uint32_t i = 0; i < n; ++i) {
    double x = r.finite(), y = r.finite();
    b.polygon.emplace_back(x, y);
  }
  n = r.count(24);
  for (uint32_t i = 0; i < n; ++i) b.polyhedron.vertices.push_back(r.vec3());
  n = r.count(4);
  for (uint32_t i = 0; i < n; ++i) b.polyhedron.faces.push_back(r.ints());
  return b;
}

void write_cone(Writer& w, const WrenchCone& c) {
  w.matrix(c.generators);
  w.matrix(c.facets);
  w.matrix(c.complement);
}
WrenchCone read_cone(Reader& r, int wrench_dim) {
  WrenchCone c;
  c.generators = r.matrix(6);
  c.facets = r.matrix(1u << 24);
  c.complement = r.matrix(6);
  if (c.generators.rows() != wrench_dim && c.generators.size() > 0) r.fail("cone generators of the wrong dimension");
  if (c.facets.size() > 0 && c.facets.cols() != wrench_dim) r.fail("cone facets of the wrong dimension");
  if (c.complement.size() > 0 && c.complement.cols() != wrench_dim) r.fail("cone complement of the wrong dimension");
  return c;
}

// Pose cones. Built ones are derived from their contacts: the generators are
// contact_generators() of them and the facets facets_from_support() of the facet source
// generators, so only the complement and the support indices are stored (the normals and the
// generators are most of a model's bytes otherwise). Any other cone is stored as it is.
enum PoseConeKind : uint8_t { kDerived = 0, kDerivedExplicitFacets = 1, kExplicit = 2 };

bool derived_generators(const WrenchCone& c, const std::vector<ContactPoint>& contacts, const Task& t) {
  if (contacts.empty()) return false;
  Eigen::MatrixXd g;
  try {
    g = contact_generators(contacts, t, false, t.cone_sides);
  } catch (const Error&) {
    return false;
  }
  return g.rows() == c.generators.rows() && g.cols() == c.generators.cols() &&
         (g.array() == c.generators.array()).all();
}

void write_pose_cone(Writer& w, const WrenchCone& c, const std::vector<ContactPoint>& contacts,
                     const Task& t) {
  if (!derived_generators(c, contacts, t)) {
    w.u8(kExplicit);
    write_cone(w, c);
    return;
  }
  const bool support = c.facets.rows() > 0 && c.facet_support.cols() == c.facets.rows();
  w.u8(support ? kDerived : kDerivedExplicitFacets);
  w.matrix(c.complement);
  if (!support) {
    w.matrix(c.facets);
    return;
  }
  const int width = c.facet_support.maxCoeff() < 256 ? 1 : 2;
  w.u32(static_cast<uint32_t>(c.facet_support.rows()));
  w.u32(static_cast<uint32_t>(c.facet_support.cols()));
  w.u8(static_cast<uint8_t>(width));
  for (Eigen::Index f = 0; f < c.facet_support.cols(); ++f)
    for (Eigen::Index i = 0; i < c.facet_support.rows(); ++i) {
      const int v = c.facet_support(i, f);
      CFID_DEMAND(v >= 0 && v < 65536);
      w.u8(static_cast<uint8_t>(v & 0xff));
      if (width == 2) w.u8(static_cast<uint8_t>(v >> 8));
    }
}

WrenchCone read_pose_cone(Reader& r, const std::vector<ContactPoint>& contacts, const Task& t,
                          int facet_cone_sides, int wrench_dim) {
  const uint8_t kind = r.u8();
  if (kind == kExplicit) return read_cone(r, wrench_dim);
  if (kind != kDerived && kind != kDerivedExplicitFacets) r.fail("unknown pose cone kind " + std::to_string(kind));
  Eigen::MatrixXd complement = r.matrix(6);
  Eigen::MatrixXd facets;
  Eigen::MatrixXi support;
  if (kind == kDerivedExplicitFacets) {
    facets = r.matrix(1u << 24);
  } else {
    const uint32_t rows = r.u32(), cols = r.u32();
    if (rows > 5) r.fail("facet support of " + std::to_string(rows) + " rows");
    const uint8_t width = r.u8();
    if (width != 1 && width != 2) r.fail("facet support index width " + std::to_string(width));
    if (rows > 0 && cols > (r.left() / (width * rows))) r.fail("facet support exceeds the file");
    support.resize(rows, cols);
    for (uint32_t f = 0; f < cols; ++f)
      for (uint32_t i = 0; i < rows; ++i) {
        int v = r.u8();
        if (width == 2) v |= static_cast<int>(r.u8()) << 8;
        support(i, f) = v;
      }
  }
  WrenchSpaceParams params;
  params.facet_cone_sides = facet_cone_sides;
  try {
    return restore_pose_cone(contacts, t, params, std::move(complement), std::move(support),
                             std::move(facets));
  } catch (const InputError& e) {
    r.fail(e.what());
  }
}

}  // namespace

std::string serialize_model_payload(const Model& m) {
  Writer w;
  const Task& t = m.task;
  w.str(t.name);
  w.i32(t.dim);
  write_body(w, t.a);
  write_body(w, t.b);
  w.f64(t.friction);
  w.i32(t.cone_sides);
  w.vec3(t.contact_uncertainty);
  w.f64(t.contact_tolerance);
  w.f64(t.force_threshold);
  for (const Range* r : {&t.x, &t.y, &t.z, &t.theta, &t.roll, &t.pitch, &t.yaw}) write_range(w, *r);
  w.str(t.goal);
  w.f64(t.voxel_size);
  w.i32(m.facet_cone_sides);

  w.u32(static_cast<uint32_t>(m.cfs.size()));
  for (const auto& cf : m.cfs) {
    w.str(cf.name);
    w.u32(static_cast<uint32_t>(cf.contacts.size()));
    for (const auto& c : cf.contacts) w.str(c);
    w.ints(cf.neighbours);
    w.f64(cf.phi_res);
    w.f64(cf.omega_ratio);
    write_cone(w, cf.resulting_cone);
    w.u32(static_cast<uint32_t>(cf.poses.size()));
    for (const auto& p : cf.poses) {
      for (int i = 0; i < 7; ++i) w.f64(p.pose[i]);
      w.u32(static_cast<uint32_t>(p.contacts.size()));
      for (const auto& c : p.contacts) {
        w.vec3(c.point);
        w.vec3(c.normal);
        w.i32(c.principal);
      }
      write_pose_cone(w, p.cone, p.contacts, t);
      w.ints(p.neighbours);
    }
  }
  w.matrix(m.gamma_f);
  w.matrix(m.gamma);
  w.matrix(m.gamma_iou);
  return std::move(w.bytes());
}

std::string encode_model_file(Model& model) {
  std::string payload = serialize_model_payload(model);
  model.hash = sha256_hex(payload);
  Writer h;
  h.bytes().append(kMagic, 8);
  h.u32(kModelFormatVersion);
  h.u32(kByteOrderMark);
  h.u64(payload.size());
  for (size_t i = 0; i < 32; ++i) {
    h.u8(static_cast<uint8_t>(std::stoi(model.hash.substr(2 * i, 2), nullptr, 16)));
  }
  return h.bytes() + payload;
}

Model decode_model_file(const std::string& bytes, const std::string& name) {
  if (bytes.size() < kHeaderSize) {
    if (bytes.size() >= 8 && std::memcmp(bytes.data(), kMagic, 8) != 0)
      throw InputError(name + ": not a cfid model file (bad magic)");
    throw InputError(name + ": truncated model file (" + std::to_string(bytes.size()) +
                     " bytes, the header alone is " + std::to_string(kHeaderSize) + ")");
  }
  if (std::memcmp(bytes.data(), kMagic, 8) != 0) {
    throw InputError(name + ": not a cfid model file (bad magic)");
  }
  Reader head(bytes, 8, name);
  uint32_t version = head.u32();
  uint32_t order = head.u32();
  if (order != kByteOrderMark) {
    throw InputError(name + ": model file written with another byte order (mark 0x" +
                     [&] { char b[16]; std::snprintf(b, sizeof b, "%08x", order); return std::string(b); }() +
                     ")");
  }
  if (version != kModelFormatVersion) {
    throw InputError(name + ": model file format version " + std::to_string(version) +
                     ", this cfid reads version " + std::to_string(kModelFormatVersion) +
                     ": rebuild it with `cfid model build`");
  }
  uint64_t size = head.u64();
  if (size != bytes.size() - kHeaderSize) {
    throw InputError(name + ": truncated or padded model file (header says " + std::to_string(size) +
                     " payload bytes, file has " + std::to_string(bytes.size() - kHeaderSize) + ")");
  }
  std::string stored_hash;
  static const char* kHex = "0123456789abcdef";
  for (int i = 0; i < 32; ++i) {
    uint8_t b = head.u8();
    stored_hash.push_back(kHex[b >> 4]);
    stored_hash.push_back(kHex[b & 15]);
  }
  const std::string actual = sha256_hex(bytes.data() + kHeaderSize, bytes.size() - kHeaderSize);
  if (actual != stored_hash) {
    throw InputError(name + ": corrupt model file: content hash " + actual.substr(0, 16) +
                     "... does not match the stored " + stored_hash.substr(0, 16) + "...");
  }

  Reader r(bytes, kHeaderSize, name);
  Model m;
  Task& t = m.task;
  t.path = "";
  t.name = r.str();
  t.dim = r.i32();
  if (t.dim != 2 && t.dim != 3) r.fail("dim " + std::to_string(t.dim));
  t.a = read_body(r);
  t.b = read_body(r);
  t.friction = r.finite();
  t.cone_sides = r.i32();
  t.contact_uncertainty = r.vec3();
  t.contact_tolerance = r.finite();
  t.force_threshold = r.finite();
  for (Range* rg : {&t.x, &t.y, &t.z, &t.theta, &t.roll, &t.pitch, &t.yaw}) *rg = read_range(r);
  t.goal = r.str();
  t.voxel_size = r.finite();
  m.facet_cone_sides = r.i32();
  if (m.facet_cone_sides != 0 && (m.facet_cone_sides < 3 || m.facet_cone_sides > 1000))
    r.fail("facet_cone_sides " + std::to_string(m.facet_cone_sides));
  const int wd = wrench_dim(t);

  uint32_t n_cf = r.count(8);
  m.cfs.resize(n_cf);
  for (auto& cf : m.cfs) {
    cf.name = r.str();
    uint32_t nc = r.count(4);
    for (uint32_t i = 0; i < nc; ++i) cf.contacts.push_back(r.str());
    cf.neighbours = r.ints();
    for (int nb : cf.neighbours)
      if (nb < 0 || nb >= static_cast<int>(n_cf)) r.fail("CF '" + cf.name + "' has neighbour " + std::to_string(nb));
    cf.phi_res = r.finite();
    cf.omega_ratio = r.finite();
    cf.resulting_cone = read_cone(r, wd);
    uint32_t np = r.count(56);
    cf.poses.resize(np);
    for (auto& p : cf.poses) {
      for (int i = 0; i < 7; ++i) p.pose[i] = r.finite();
      uint32_t ncp = r.count(52);
      p.contacts.resize(ncp);
      for (auto& c : p.contacts) {
        c.point = r.vec3();
        c.normal = r.vec3();
        c.principal = r.i32();
        if (c.principal < 0 || c.principal >= static_cast<int>(nc)) r.fail("contact point of an unknown principal contact");
      }
      p.cone = read_pose_cone(r, p.contacts, t, m.facet_cone_sides, wd);
      p.neighbours = r.ints();
      for (int nb : p.neighbours)
        if (nb < 0 || nb >= static_cast<int>(np)) r.fail("pose neighbour out of range in CF '" + cf.name + "'");
    }
  }
  m.gamma_f = r.matrix(n_cf);
  m.gamma = r.matrix(n_cf);
  m.gamma_iou = r.matrix(n_cf);
  for (const Eigen::MatrixXd* g : {&m.gamma_f, &m.gamma, &m.gamma_iou}) {
    if (g->size() > 0 && (g->rows() != n_cf || g->cols() != n_cf)) r.fail("similarity matrix is not n_cf x n_cf");
  }
  if (r.pos() != bytes.size()) r.fail("trailing bytes after the model");
  m.hash = stored_hash;
  return m;
}

void save_model(Model& model, const std::string& path) {
  write_file_atomically(path, encode_model_file(model));
}

Model load_model(const std::string& path) {
  std::string bytes = read_file(path);
  return decode_model_file(bytes, path);
}

}  // namespace cfid::model
