// Writes the generated part of the seed corpora (tests/fuzz/corpus/): model payloads, plans,
// LCM messages, motion CSV and ATI frame sequences, made by cfid's own writers from the
// bundled 2D model. The hand-written and copied seeds are committed as they are.
//   build-fuzz/fuzz/make_seeds tests/fuzz/corpus
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "common/demo_csv.h"
#include "drivers/sensor/ati_netcan.h"
#include "estimator/decode/decoder.h"
#include "lcmtypes/wire_check.h"
#include "plan/plan_file.h"
#include "planner_export/make_plan.h"
#include "tests/fuzz/fuzz_model.h"

using namespace cfid;

static std::string g_root;

static void put(const std::string& harness, const std::string& name, const std::string& bytes) {
  const std::string dir = g_root + "/" + harness;
  mkdir(dir.c_str(), 0755);
  std::ofstream(dir + "/" + name, std::ios::binary) << bytes;
}

template <typename T>
static std::string lcm_seed(uint8_t kind, T& msg) {
  std::string s(1, static_cast<char>(kind));
  const int64_t recv = 1'700'000'000'000'000;
  for (int i = 0; i < 8; ++i) s.push_back(static_cast<char>((recv >> (8 * i)) & 0xff));
  std::vector<char> buf(msg.getEncodedSize());
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return s + std::string(buf.begin(), buf.end());
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds CORPUS_DIR\n");
    return 2;
  }
  g_root = argv[1];
  const model::Model m = fuzz::build_rect_model();

  put("fuzz_model_file", "rect_corner_2d.payload", model::serialize_model_payload(m));

  std::vector<MotionSample> motion(3);
  for (int i = 0; i < 3; ++i) {
    motion[i].t = 0.001 * i;
    motion[i].p = Eigen::Vector3d(0.1 * i, 0.2, 0.3);
  }
  put("fuzz_demo_csv", "motion.csv", format_motion_csv(motion));

  // A plan over the model's first CFs, as the exporter and `cfid identify` write them.
  std::vector<decode::DecodedStep> steps;
  for (int i = 0; i < std::min(3, m.n_cf()); ++i) {
    decode::DecodedStep s;
    s.cf = i;
    s.t_start = 0.1 + i;
    s.t_end = 0.9 + i;
    s.confidence = 0.8;
    s.wrench_mean << 1, -2, 0.01, 0, 0, 0;
    steps.push_back(s);
  }
  const plan::Plan p = planner_export::make_plan(m, steps, "fuzz", "viterbi");
  put("fuzz_plan", "rect_plan.yaml", "\x01" + plan::format_plan(p));

  // LCM: one message of each type (first byte: the harness's type index).
  cfid::wrench_t w{};
  w.utime = 1'700'000'000'000'000;
  put("fuzz_lcm", "wrench", lcm_seed(0, w));
  cfid::ft_command_t c{};
  c.utime = w.utime;
  c.command = 1;
  put("fuzz_lcm", "ft_command", lcm_seed(2, c));
  cfid::cf_model_t cm{};
  cm.utime = w.utime;
  cm.model_hash = m.hash;
  cm.task = m.task.name;
  cm.dim = 2;
  for (const auto& cf : m.cfs) cm.cf_names.push_back(cf.name);
  cm.n_cf = static_cast<int32_t>(cm.cf_names.size());
  for (int i = 0; i < m.n_cf(); ++i)
    for (int j : m.cfs[i].neighbours)
      if (i < j) {
        cm.edge_from.push_back(i);
        cm.edge_to.push_back(j);
      }
  cm.n_edges = static_cast<int32_t>(cm.edge_from.size());
  put("fuzz_lcm", "cf_model", lcm_seed(6, cm));
  put("fuzz_lcm", "cf_model_to_exporter", lcm_seed(9, cm));
  cfid::cf_path_t path{};
  path.utime = w.utime;
  path.model_hash = m.hash;
  path.decoder = "viterbi";
  for (const auto& s : steps) {
    cfid::cf_path_step_t st{};
    st.cf = s.cf;
    st.t_start = s.t_start;
    st.t_end = s.t_end;
    st.confidence = s.confidence;
    st.is_final = true;
    path.steps.push_back(st);
  }
  path.n_steps = static_cast<int32_t>(path.steps.size());
  path.t_now = 5;
  path.t_last_contact = 2.9;
  put("fuzz_lcm", "cf_path", lcm_seed(7, path));
  put("fuzz_lcm", "cf_path_to_exporter", lcm_seed(10 | 0x80, path));

  // ATI Net CAN: poll, the two answer frames, poll (harness record format, fuzz_netcan.cc).
  const drivers::AtiCalibration cal = drivers::simulated_calibration();
  drivers::AtiNetCanEmulator::Identity id;
  id.base_id = 1;
  drivers::AtiNetCanEmulator emu(cal, id);
  drivers::AtiNetCanDecoder dec(1);
  drivers::CanFrame out[3];
  const int n = emu.respond(dec.gauge_request(), Wrench::Constant(1.0), 0, out);
  std::string seq = {1, 1, 0x11};
  for (int k = 0; k < n; ++k) {
    seq.push_back(0x10);
    seq.push_back(static_cast<char>(out[k].id & 0xf));
    seq.push_back(static_cast<char>(out[k].dlc));
    seq.append(reinterpret_cast<const char*>(out[k].data.data()), 8);
  }
  seq.push_back(0x11);
  put("fuzz_netcan", "poll_answer_poll", seq);
  return 0;
}
