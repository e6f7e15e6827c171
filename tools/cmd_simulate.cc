// `cfid simulate`: demonstrations through a CF sequence (or random walks through the graph),
// with their labels and truth.json, from a model file.
#include <cstdio>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "common/cli/args.h"
#include "common/cli/run_guarded.h"
#include "common/demo_csv.h"
#include "common/errors.h"
#include "estimator/model/model_file.h"
#include "estimator/simulate/simulate.h"
#include "estimator/simulate/motion.h"
#include "estimator/simulate/truth_file.h"
#include "tools/command.h"

namespace cfid::tools {
namespace {

constexpr const char* kProgram = "cfid simulate";

std::string strip_suffix(const std::string& path, const std::string& suffix) {
  if (path.size() > suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0)
    return path.substr(0, path.size() - suffix.size());
  return path;
}

std::string base_name(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// "dir/demo.csv", 3 -> "dir/demo_003.csv"; "d/x.labels.csv" -> "d/x_003.labels.csv" (the
// index goes before the first dot of the file name).
std::string indexed(const std::string& path, int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "_%03d", index);
  const auto slash = path.find_last_of('/');
  const size_t name_start = slash == std::string::npos ? 0 : slash + 1;
  const auto dot = path.find('.', name_start + 1);
  if (dot == std::string::npos) return path + buf;
  return path.substr(0, dot) + buf + path.substr(dot);
}

struct Output {
  std::string csv, labels, truth, motion;
  std::vector<std::string> sequence;
  uint64_t seed = 0;
};

int run(const Args& args) {
  cli::ArgParser parser(kProgram,
                   "cfid simulate --model M.cfm (--sequence \"CF;CF;...\" | --random N) --out demo.csv "
                   "[--labels labels.csv] [--truth demo.truth.json] [--motion-out demo.motion.csv] "
                   "[--seed N] [--params sim.yaml]\n\n"
                   "A demonstration at 1 kHz through the given contact formations (canonical names;\n"
                   "\"none\" for a no-contact gap): wrenches from each CF's wrench space along its pose\n"
                   "samples, smooth force build-up and transitions, dwell times, gaps at the start and\n"
                   "the end, sensor noise and a residual bias. Writes the demo CSV, the labels (t,cf)\n"
                   "and a truth.json (sequence, segments). Each step must be a graph transition or\n"
                   "pass through \"none\". --random N draws N random walks instead; the files get an\n"
                   "index (demo_000.csv, ...).");
  parser.option("model", "model file (.cfm) from `cfid model build`");
  parser.option("sequence", "CF names separated by ';', \"none\" for a gap");
  parser.option("random", "number of random walks through the graph (instead of --sequence)");
  parser.option("out", "demonstration CSV to write");
  parser.option("labels", "labels CSV to write (t,cf); default: OUT without .csv + .labels.csv");
  parser.option("truth", "truth.json to write; default: OUT without .csv + .truth.json");
  parser.option("motion-out",
                "B's pose in a robot's base frame per sample to write (t,px,py,pz,qw,qx,qy,qz): "
                "A at a random pose, the arm's noise 0.05 mm and 0.0005 rad per axis");
  parser.option("seed", "random seed (walk i of --random uses seed + i)", "1");
  parser.option("params", "simulator parameters (YAML, keys of SimParams)");
  if (!parser.parse(args)) return kExitOk;

  if (!parser.has("model")) throw InputError(std::string(kProgram) + ": --model is required");
  if (!parser.has("out")) throw InputError(std::string(kProgram) + ": --out is required");
  if (parser.has("sequence") == parser.has("random"))
    throw InputError(std::string(kProgram) + ": give exactly one of --sequence and --random");
  const long seed = parser.get_int("seed");
  if (seed < 0) throw InputError(std::string(kProgram) + ": '--seed': must be >= 0");

  simulate::SimParams params;
  if (parser.has("params")) params = simulate::load_sim_params(parser.get("params"));
  params.seed = static_cast<uint64_t>(seed);
  simulate::validate(params);

  const model::Model model = model::load_model(parser.get("model"));

  const std::string out = parser.get("out");
  const std::string stem = strip_suffix(out, ".csv");
  const std::string labels = parser.has("labels") ? parser.get("labels") : stem + ".labels.csv";
  const std::string truth = parser.has("truth") ? parser.get("truth") : stem + ".truth.json";
  const std::string motion = parser.has("motion-out") ? parser.get("motion-out") : "";
  if (labels == out || truth == out || truth == labels || motion == out || motion == labels ||
      motion == truth)
    throw InputError(std::string(kProgram) +
                     ": --out, --labels, --truth and --motion-out must be different files");

  std::vector<Output> outputs;
  if (parser.has("sequence")) {
    Output o{out, labels, truth, motion, simulate::parse_sequence(parser.get("sequence")),
             params.seed};
    simulate::check_sequence(model, o.sequence);
    outputs.push_back(o);
  } else {
    const long n = parser.get_int("random");
    if (n < 1 || n > 100000)
      throw InputError(std::string(kProgram) + ": '--random': must be in 1..100000, got " +
                       std::to_string(n));
    for (int i = 0; i < n; ++i) {
      const uint64_t s = params.seed + static_cast<uint64_t>(i);
      outputs.push_back({indexed(out, i), indexed(labels, i), indexed(truth, i),
                         motion.empty() ? "" : indexed(motion, i),
                         simulate::random_walk(model, params, s), s});
    }
  }

  // Everything is checked; now simulate and write, one demonstration at a time.
  for (const auto& o : outputs) {
    simulate::SimParams p = params;
    p.seed = o.seed;
    const simulate::SimulatedDemo demo = simulate::simulate(model, o.sequence, p);
    std::string seq_text;
    for (const auto& s : o.sequence) seq_text += (seq_text.empty() ? "" : ";") + s;
    const std::string comment = "cfid simulate: model " + model.hash + " (" + model.task.name +
                                "), seed " + std::to_string(o.seed) + ", sequence " + seq_text;
    write_file_atomically(o.csv, format_demo_csv(demo.samples, comment));
    write_file_atomically(o.labels, format_labels_csv(demo.labels));
    std::string name = base_name(strip_suffix(o.csv, ".csv"));
    write_file_atomically(o.truth, simulate::format_truth_json(demo, model, name, base_name(o.csv),
                                                                base_name(o.labels)));
    if (!o.motion.empty()) {
      simulate::MotionParams mp;
      mp.seed = o.seed;
      write_file_atomically(o.motion, format_motion_csv(simulate::simulate_motion(model, demo, mp)));
    }
    std::printf("%s: %.3f s, %zu samples, %zu segments (%s)\n", o.csv.c_str(), demo.duration_s,
                demo.samples.size(), demo.segments.size(), seq_text.c_str());
  }
  return kExitOk;
}

int main_simulate(const Args& args) { return cli::run_guarded(kProgram, [&] { return run(args); }); }

}  // namespace

CFID_COMMAND("simulate", "simulate a demonstration through a CF sequence (with labels)", main_simulate);

}  // namespace cfid::tools
