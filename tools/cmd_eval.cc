// `cfid eval`: identify every labelled demonstration in a folder and score each decoder.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "common/cli/args.h"
#include "common/cli/run_guarded.h"
#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/parallel_for.h"
#include "estimator/config/estimator_config.h"
#include "estimator/decode/decoder.h"
#include "estimator/decode/metrics.h"
#include "estimator/filter/filter.h"
#include "estimator/model/progress.h"
#include "estimator/offline/demo_folder.h"
#include "estimator/offline/demo_input.h"
#include "estimator/offline/grip_estimate.h"
#include "estimator/offline/identify.h"
#include "tools/command.h"
#include "tools/identify_options.h"

namespace cfid::tools {

namespace {

// RFC 4180: a field with a comma, a quote or a line break is quoted, its quotes doubled
// (decoder variants are named "viterbi|KEY=V,KEY=V").
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// A decoder to score: a method with decoder overrides (one --decoder-grid combination).
struct Scored {
  decode::Method method;
  std::vector<std::string> overrides;
  std::string name;  // method, then |KEY=V,... for a variant
};

std::vector<decode::Method> parse_methods(const std::string& list) {
  std::vector<decode::Method> methods;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) methods.push_back(decode::parse_method(item, "--decoders"));
  if (methods.empty()) throw InputError("--decoders: empty list");
  return methods;
}

// The decoder variants: every combination of --decoder-grid's values (one empty variant
// without it), each a list of decoder overrides checked as the config's own keys.
std::vector<std::vector<std::string>> decoder_variants(const std::string& grid) {
  std::vector<std::vector<std::string>> variants(1);
  std::stringstream ss(grid);
  std::string kv;
  while (ss >> kv) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == kv.size())
      throw InputError("--decoder-grid: '" + kv + "': expected KEY=V1,V2,...");
    std::vector<std::vector<std::string>> next;
    std::stringstream vs(kv.substr(eq + 1));
    std::string v;
    while (std::getline(vs, v, ','))
      for (const auto& base_variant : variants) {
        auto x = base_variant;
        x.push_back(kv.substr(0, eq) + "=" + v);
        next.push_back(x);
      }
    variants.swap(next);
  }
  return variants;
}

std::vector<Scored> scored_decoders(const std::vector<decode::Method>& methods,
                                    const std::vector<std::vector<std::string>>& variants) {
  std::vector<Scored> scored;
  for (const auto m : methods)
    for (const auto& v : variants) {
      Scored x{m, v, decode::to_string(m)};
      for (size_t k = 0; k < v.size(); ++k) x.name += (k ? "," : "|") + v[k];
      scored.push_back(x);
    }
  return scored;
}

// One demonstration identified once and scored under every decoder.
struct DemoResult {
  struct Row {
    decode::Scores scores;
    std::vector<std::string> identified;
  };
  std::vector<Row> rows;  // one per scored decoder
  decode::Truth truth;
  std::string grip_line;  // with --estimate-grip
};

std::string grip_line(const offline::DemoFiles& d, const offline::GripCorrection& g) {
  char line[256];
  std::snprintf(line, sizeof line, "%-10s grip offset %+.4f %+.4f %+.4f m (%s, %d samples, rms %.2f -> %.2f)\n",
                d.name.c_str(), g.grip.offset.x(), g.grip.offset.y(), g.grip.offset.z(),
                g.grip.ok ? "estimated" : g.grip.too_far ? "beyond the prior, not corrected"
                                                          : "too few samples, not corrected",
                g.grip.samples, g.grip.rms_before, g.grip.rms_after);
  return line;
}

// With estimate_grip the filter runs on the grip-corrected samples with the correction's
// params.
DemoResult evaluate_demo(const offline::DemoFiles& d, const offline::IdentifySetup& setup,
                         const std::vector<Scored>& scored, bool use_motion, bool estimate_grip,
                         const offline::SampleProgressFn& progress) {
  DemoResult out;
  const auto samples = offline::read_demo(d.demo);
  const auto labels = read_labels_csv(d.labels);
  std::vector<MotionSample> motion;
  if (use_motion) motion = read_motion_csv(d.motion);
  out.truth = d.truth.empty() ? decode::truth_from_labels(labels) : decode::read_truth_json(d.truth);
  filter::FilterParams fp = offline::at_input_rate(setup.filter, samples);
  const std::vector<WrenchSample>* input = &samples;
  offline::GripCorrection g;
  if (estimate_grip) {
    g = offline::correct_grip_offset(setup.model, fp, setup.decoder, samples);
    out.grip_line = grip_line(d, g);
    input = &g.samples;
    fp = g.params;
  }
  const auto filter = filter::make_filter(setup.model, fp);
  const decode::BeliefTrace trace = offline::run_filter(*filter, *input, use_motion ? &motion : nullptr, progress);
  out.rows.resize(scored.size());
  for (size_t m = 0; m < scored.size(); ++m) {
    decode::DecoderParams dp = config::decoder_with(setup.decoder, scored[m].overrides);
    dp.method = scored[m].method;
    const auto steps = decode::decode(trace, setup.model, dp);
    DemoResult::Row& r = out.rows[m];
    r.scores = decode::score_plan(steps, setup.model, labels, out.truth);
    for (const auto& st : steps) r.identified.push_back(setup.model.cfs[st.cf].name);
  }
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string out;
  for (size_t k = 0; k < v.size(); ++k) out += (k ? ";" : "") + v[k];
  return out;
}

// The results CSV (one row per demonstration and decoder) and the totals per decoder; with
// `verbose` each row printed as it is added.
std::string tabulate(const std::vector<offline::DemoFiles>& demos, const std::vector<DemoResult>& results,
                     const std::vector<Scored>& scored, bool verbose, std::vector<offline::Totals>& totals) {
  std::string csv = "demo,decoder,frame_accuracy,exact,edit_distance,boundary_ms,identified,demonstrated\n";
  for (size_t i = 0; i < demos.size(); ++i) {
    const offline::DemoFiles& d = demos[i];
    if (verbose) std::printf("%s", results[i].grip_line.c_str());
    for (size_t m = 0; m < scored.size(); ++m) {
      const DemoResult::Row& r = results[i].rows[m];
      const decode::Scores& s = r.scores;
      totals[m].add(s);
      char nums[96];
      std::snprintf(nums, sizeof nums, "%.4f,%d,%d,%.1f", s.frame_accuracy, s.exact_sequence ? 1 : 0,
                    s.edit_distance, 1e3 * s.boundary_error_s);
      csv += csv_field(d.name) + "," + csv_field(scored[m].name) + "," + nums + "," +
             csv_field(joined(r.identified)) + "," + csv_field(joined(results[i].truth.sequence)) + "\n";
      if (verbose) {
        std::printf("%-10s %-9s frames %.3f  exact %-3s  edit %d  boundary %4.0f ms :", d.name.c_str(),
                    scored[m].name.c_str(), s.frame_accuracy, s.exact_sequence ? "yes" : "no", s.edit_distance,
                    1e3 * s.boundary_error_s);
        for (const auto& name : r.identified) std::printf(" [%s]", name.c_str());
        std::printf("\n");
      }
    }
  }
  return csv;
}

void print_totals(const std::vector<Scored>& scored, const std::vector<offline::Totals>& totals) {
  std::printf("%-10s %15s %15s %14s %16s\n", "decoder", "frame accuracy", "exact sequence", "edit distance",
              "boundary error");
  for (size_t m = 0; m < scored.size(); ++m) {
    const offline::Totals& t = totals[m];
    std::printf("%-10s %15.3f %9d/%-5d %14.2f %13.0f ms\n", scored[m].name.c_str(), t.frame_accuracy / t.n,
                t.exact, t.n, static_cast<double>(t.edit) / t.n, 1e3 * t.boundary / t.n);
  }
}

int run_eval(const Args& args) {
  return cli::run_guarded("cfid eval", [&]() {
    cli::ArgParser p("cfid eval",
                "cfid eval (--model M.cfm | --task-per-demo) --demos DIR [--decoders paper,viterbi,fixed-lag] "
                "[--config estimator.yaml] [--particles N] [--seed N] [--set KEYS] [--estimate-grip] "
                "[--motion] [--jobs N] [--results R.csv] [--quiet]");
    add_identify_options(p);
    p.flag("task-per-demo", "each demo_XXX has its own demo_XXX.task.yaml (built and cached)");
    p.option("demos", "folder of demo_XXX.csv (or .lcmlog) + demo_XXX.labels.csv [+ .truth.json]");
    p.option("decoders", "decoders to score, comma-separated", "paper,viterbi,fixed-lag");
    p.flag("verbose", "one line per demonstration and decoder");
    p.flag("quiet", "no progress on stderr");
    p.flag("motion", "the robot's motion as a second witness: each demo_XXX.motion.csv (every "
                     "demonstration needs one)");
    p.option("results", "CSV to write: one row per demonstration and decoder (scores, sequences)");
    p.option("jobs", "demonstrations identified in parallel (default: 1)");
    p.option("decoder-grid",
             "decoder settings to score on the same beliefs: 'KEY=V1,V2 KEY=V1,...' (decoder keys); "
             "every combination is scored, named method|KEY=V,...");
    p.flag("estimate-grip",
           "estimate the grip offset from a first identification, then identify the corrected "
           "demonstration (filter.grip_sigma_position: the prior)");
    if (!p.parse(args)) return kExitOk;
    if (!p.has("demos")) throw InputError("cfid eval: --demos is required");
    const bool per_demo = p.has("task-per-demo");
    if (per_demo == (p.has("model") || p.has("task")))
      throw InputError("cfid eval: give one of --model, --task or --task-per-demo");
    const std::vector<decode::Method> methods = parse_methods(p.get("decoders"));
    const std::vector<Scored> scored = scored_decoders(methods, decoder_variants(p.get("decoder-grid")));
    const auto demos = offline::find_demos(p.get("demos"), per_demo);
    const bool use_motion = p.has("motion");
    if (use_motion)
      for (const auto& d : demos)
        if (d.motion.empty())
          throw InputError("--motion: " + d.demo + " has no " + d.name + ".motion.csv beside it");
    offline::IdentifyConfig base = identify_config(p);
    for (const auto& s : scored) base.need_similarity |= s.method == decode::Method::kPaper;

    const int jobs = p.has("jobs") ? static_cast<int>(p.get_int("jobs")) : 1;
    if (jobs < 1 || jobs > 64) throw InputError("--jobs: must be in 1..64");
    // Progress on stderr (stdout carries the scores): the model builds' lines, and one bar
    // (plain lines when stderr is not a terminal) over the folder's filter work, in units of
    // the demonstrations' file sizes (their samples) so that the time left is the share left.
    const bool quiet = p.has("quiet");
    const bool terminal = isatty(STDERR_FILENO) != 0;
    std::mutex print_mutex;
    model::ProgressPrinter printer(stderr, terminal);
    auto progress = [&](const std::string& line) {
      if (quiet) return;
      std::lock_guard<std::mutex> lock(print_mutex);
      std::fprintf(stderr, "%s%s\n", terminal ? "\r\033[K" : "", line.c_str());
    };
    model::StageFn folder_stage;
    if (!quiet)
      folder_stage = [&](const std::string& name, long done, long total) {
        std::lock_guard<std::mutex> lock(print_mutex);
        printer(name, done, total);
      };
    std::vector<long> units(demos.size());
    long all_units = 0;
    for (size_t i = 0; i < demos.size(); ++i) {
      std::error_code ec;
      const auto bytes = std::filesystem::file_size(demos[i].demo, ec);
      units[i] = std::max(1L, ec ? 1L : static_cast<long>(bytes / 1024));
      all_units += units[i];
    }

    offline::IdentifySetup shared;
    if (!per_demo) shared = offline::load_identify_setup(base, progress);
    // Filled by the workers, printed in order.
    std::vector<DemoResult> results(demos.size());
    {
      model::StageCounter counter(folder_stage,
                                  "eval (" + std::to_string(demos.size()) + " demonstrations)", all_units);
      parallel_for(static_cast<int>(demos.size()), jobs, [&](int i, int) {
        const offline::DemoFiles& d = demos[static_cast<size_t>(i)];
        const long mine = units[static_cast<size_t>(i)];
        long counted = 0;  // of `mine`, passed to the counter
        const offline::SampleProgressFn demo_progress = [&](long done, long total) {
          const long now = total > 0 ? mine * done / total : 0;
          if (now > counted) counter.add(now - counted);
          counted = std::max(counted, now);
        };
        offline::IdentifySetup own;
        if (per_demo) {
          offline::IdentifyConfig c = base;
          c.task_path = d.task;
          own = offline::load_identify_setup(c, progress);
        }
        results[static_cast<size_t>(i)] = evaluate_demo(d, per_demo ? own : shared, scored, use_motion,
                                                        p.has("estimate-grip"), demo_progress);
        if (counted < mine) counter.add(mine - counted);
      });
    }
    std::vector<offline::Totals> totals(scored.size());
    const std::string csv = tabulate(demos, results, scored, p.has("verbose"), totals);
    if (p.has("results")) write_file_atomically(p.get("results"), csv);
    std::printf("%zu demonstrations in %s\n", demos.size(), p.get("demos").c_str());
    print_totals(scored, totals);
    return kExitOk;
  });
}

}  // namespace

CFID_COMMAND("eval", "score the decoders on a folder of labelled demonstrations", run_eval);

}  // namespace cfid::tools
