// `cfid eval`: identify every labelled demonstration in a folder and score each decoder.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/parallel_for.h"
#include "estimator/decode/decoder.h"
#include "estimator/decode/grip_estimate.h"
#include "estimator/decode/identify.h"
#include "estimator/decode/metrics.h"
#include "estimator/filter/particle_filter.h"
#include "tools/args.h"
#include "tools/command.h"

namespace cfid::tools {

namespace {

namespace fs = std::filesystem;

struct Demo {
  std::string name, csv, labels, truth, task;
};

std::vector<Demo> find_demos(const std::string& dir, bool task_per_demo) {
  if (!fs::is_directory(dir)) throw InputError("--demos: '" + dir + "' is not a directory");
  std::vector<Demo> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string file = e.path().filename().string();
    const std::string suffix = ".labels.csv";
    if (file.size() <= suffix.size() || file.compare(file.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    Demo d;
    d.name = file.substr(0, file.size() - suffix.size());
    d.labels = e.path().string();
    d.csv = (fs::path(dir) / (d.name + ".csv")).string();
    if (!fs::exists(d.csv)) {
      const std::string log = (fs::path(dir) / (d.name + ".lcmlog")).string();
      if (!fs::exists(log)) throw InputError(d.labels + ": no " + d.name + ".csv or .lcmlog beside it");
      d.csv = log;
    }
    const fs::path truth = fs::path(dir) / (d.name + ".truth.json");
    if (fs::exists(truth)) d.truth = truth.string();
    d.task = (fs::path(dir) / (d.name + ".task.yaml")).string();
    if (task_per_demo && !fs::exists(d.task)) throw InputError(d.labels + ": --task-per-demo: no " + d.task);
    out.push_back(d);
  }
  std::sort(out.begin(), out.end(), [](const Demo& a, const Demo& b) { return a.name < b.name; });
  if (out.empty()) throw InputError("--demos: no demo_XXX.labels.csv in '" + dir + "'");
  return out;
}

struct Totals {
  double frame_accuracy = 0, boundary = 0;
  int exact = 0, edit = 0, n = 0;
};

int run_eval(const Args& args) {
  return run_guarded("cfid eval", [&]() {
    ArgParser p("cfid eval",
                "cfid eval (--model M.cfm | --task-per-demo) --demos DIR [--decoders paper,viterbi,fixed-lag] "
                "[--config estimator.yaml] [--particles N] [--seed N] [--estimate-grip] [--jobs N] "
                "[--results R.csv]");
    p.option("model", "model file (.cfm) for every demonstration");
    p.option("task", "task file for every demonstration (built and cached)");
    p.flag("task-per-demo", "each demo_XXX has its own demo_XXX.task.yaml (built and cached)");
    p.option("cache-dir", "model cache (default $XDG_CACHE_HOME/cfid)");
    p.option("demos", "folder of demo_XXX.csv (or .lcmlog) + demo_XXX.labels.csv [+ .truth.json]");
    p.option("decoders", "decoders to score, comma-separated", "paper,viterbi,fixed-lag");
    p.option("config", "estimator config (filter:, decoder:)");
    p.option("particles", "number of particles (overrides the config)");
    p.option("seed", "filter seed (overrides the config)");
    p.option("set", "config keys to override, 'section.key=value' pairs separated by spaces");
    p.flag("verbose", "one line per demonstration and decoder");
    p.option("results", "CSV to write: one row per demonstration and decoder (scores, sequences)");
    p.option("jobs", "demonstrations identified in parallel (default: 1)");
    p.flag("estimate-grip",
           "estimate the grip offset from a first identification, then identify the corrected "
           "demonstration (filter.grip_sigma_position: the prior)");
    if (!p.parse(args)) return kExitOk;
    if (!p.has("demos")) throw InputError("cfid eval: --demos is required");
    const bool per_demo = p.has("task-per-demo");
    if (per_demo == (p.has("model") || p.has("task")))
      throw InputError("cfid eval: give one of --model, --task or --task-per-demo");
    std::vector<decode::Method> methods;
    {
      std::stringstream ss(p.get("decoders"));
      std::string item;
      while (std::getline(ss, item, ',')) methods.push_back(decode::parse_method(item, "--decoders"));
      if (methods.empty()) throw InputError("--decoders: empty list");
    }
    const auto demos = find_demos(p.get("demos"), per_demo);
    decode::IdentifyConfig base;
    base.model_path = p.get("model");
    base.task_path = p.get("task");
    base.cache_dir = p.get("cache-dir");
    base.config_path = p.get("config");
    if (p.has("particles")) base.particles = p.get_int("particles");
    if (p.has("seed")) base.seed = p.get_int("seed");
    if (p.has("set")) base.overrides = decode::parse_overrides(p.get("set"));

    const int jobs = p.has("jobs") ? static_cast<int>(p.get_int("jobs")) : 1;
    if (jobs < 1 || jobs > 64) throw InputError("--jobs: must be in 1..64");
    std::mutex print_mutex;
    auto progress = [&](const std::string& line) {
      std::lock_guard<std::mutex> lock(print_mutex);
      std::fprintf(stderr, "%s\n", line.c_str());
    };

    decode::IdentifySetup shared;
    if (!per_demo) shared = decode::load_identify_setup(base, progress);
    // One row per demonstration and decoder, filled by the workers, printed in order.
    struct Row {
      decode::Scores scores;
      std::vector<std::string> identified;
      std::string grip_line;
    };
    std::vector<std::vector<Row>> rows(demos.size(), std::vector<Row>(methods.size()));
    std::vector<decode::Truth> truths(demos.size());
    parallel_for(static_cast<int>(demos.size()), jobs, [&](int i, int) {
      const Demo& d = demos[static_cast<size_t>(i)];
      decode::IdentifySetup own;
      if (per_demo) {
        decode::IdentifyConfig c = base;
        c.task_path = d.task;
        own = decode::load_identify_setup(c, progress);
      }
      const decode::IdentifySetup& setup = per_demo ? own : shared;
      const auto samples = decode::read_demo(d.csv);
      const auto labels = read_labels_csv(d.labels);
      truths[static_cast<size_t>(i)] =
          d.truth.empty() ? decode::truth_from_labels(labels) : decode::read_truth_json(d.truth);
      const decode::Truth& truth = truths[static_cast<size_t>(i)];
      // --estimate-grip: the filter runs on g's corrected samples with g's params.
      filter::FilterParams fp = setup.filter;
      const std::vector<WrenchSample>* input = &samples;
      decode::GripPass g;
      if (p.has("estimate-grip")) {
        g = decode::grip_pass(setup.model, fp, setup.decoder, samples);
        char line[256];
        std::snprintf(line, sizeof line,
                      "%-10s grip offset %+.4f %+.4f %+.4f m (%s, %d samples, rms %.2f -> %.2f)\n",
                      d.name.c_str(), g.grip.offset.x(), g.grip.offset.y(), g.grip.offset.z(),
                      g.grip.ok ? "estimated" : g.grip.too_far ? "beyond the prior, not corrected"
                                                                : "too few samples, not corrected",
                      g.grip.samples, g.grip.rms_before, g.grip.rms_after);
        rows[static_cast<size_t>(i)][0].grip_line = line;
        input = &g.samples;
        fp = g.params;
      }
      const auto filter = filter::make_filter(setup.model, fp);
      const decode::BeliefTrace trace = decode::run_filter(*filter, *input);
      for (size_t m = 0; m < methods.size(); ++m) {
        decode::DecoderParams dp = setup.decoder;
        dp.method = methods[m];
        const auto steps = decode::decode(trace, setup.model, dp);
        Row& r = rows[static_cast<size_t>(i)][m];
        r.scores = decode::score_plan(steps, setup.model, labels, truth);
        for (const auto& st : steps) r.identified.push_back(setup.model.cfs[st.cf].name);
      }
    });
    std::vector<Totals> totals(methods.size());
    std::string csv = "demo,decoder,frame_accuracy,exact,edit_distance,boundary_ms,identified,demonstrated\n";
    auto joined = [](const std::vector<std::string>& v) {
      std::string out;
      for (size_t k = 0; k < v.size(); ++k) out += (k ? ";" : "") + v[k];
      return out;
    };
    for (size_t i = 0; i < demos.size(); ++i) {
      const Demo& d = demos[i];
      if (p.has("verbose") && !rows[i][0].grip_line.empty()) std::printf("%s", rows[i][0].grip_line.c_str());
      for (size_t m = 0; m < methods.size(); ++m) {
        const Row& r = rows[i][m];
        const decode::Scores& s = r.scores;
        Totals& t = totals[m];
        t.frame_accuracy += s.frame_accuracy;
        t.boundary += s.boundary_error_s;
        t.exact += s.exact_sequence ? 1 : 0;
        t.edit += s.edit_distance;
        ++t.n;
        char line[160];
        std::snprintf(line, sizeof line, "%s,%s,%.4f,%d,%d,%.1f,", d.name.c_str(),
                      decode::to_string(methods[m]), s.frame_accuracy, s.exact_sequence ? 1 : 0,
                      s.edit_distance, 1e3 * s.boundary_error_s);
        csv += line + joined(r.identified) + "," + joined(truths[i].sequence) + "\n";
        if (p.has("verbose")) {
          std::printf("%-10s %-9s frames %.3f  exact %-3s  edit %d  boundary %4.0f ms :",
                      d.name.c_str(), decode::to_string(methods[m]), s.frame_accuracy,
                      s.exact_sequence ? "yes" : "no", s.edit_distance, 1e3 * s.boundary_error_s);
          for (const auto& name : r.identified) std::printf(" [%s]", name.c_str());
          std::printf("\n");
        }
      }
    }
    if (p.has("results")) write_file_atomically(p.get("results"), csv);
    std::printf("%zu demonstrations in %s\n", demos.size(), p.get("demos").c_str());
    std::printf("%-10s %15s %15s %14s %16s\n", "decoder", "frame accuracy", "exact sequence",
                "edit distance", "boundary error");
    for (size_t m = 0; m < methods.size(); ++m) {
      const Totals& t = totals[m];
      std::printf("%-10s %15.3f %9d/%-5d %14.2f %13.0f ms\n", decode::to_string(methods[m]),
                  t.frame_accuracy / t.n, t.exact, t.n, static_cast<double>(t.edit) / t.n,
                  1e3 * t.boundary / t.n);
    }
    return kExitOk;
  });
}

}  // namespace

CFID_COMMAND("eval", "score the decoders on a folder of labelled demonstrations", run_eval);

}  // namespace cfid::tools
