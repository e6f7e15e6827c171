// `cfid identify`: a demonstration (CSV or LCM log) and a model (or a task, built and cached)
// to a plan, per-sample beliefs and a picture, with the same filter as cfid-estimator.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "common/atomic_file.h"
#include "common/cli/args.h"
#include "common/cli/run_guarded.h"
#include "common/demo_csv.h"
#include "common/errors.h"
#include "estimator/decode/decoder.h"
#include "estimator/decode/metrics.h"
#include "estimator/filter/filter_params.h"
#include "estimator/filter/particle_filter.h"
#include "estimator/model/model_cache.h"
#include "estimator/model/model_file.h"
#include "estimator/model/progress.h"
#include "estimator/offline/demo_input.h"
#include "estimator/offline/grip_estimate.h"
#include "estimator/offline/identify.h"
#include "estimator/offline/plot_csv.h"
#include "plan/plan_file.h"
#include "planner_export/make_plan.h"
#include "tools/command.h"
#include "tools/data_dir.h"
#include "tools/identify_options.h"

namespace cfid::tools {

namespace {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The project's venv python (scripts/setup.sh), else python3 on PATH; refuses when it has no
// matplotlib.
std::string plotting_python() {
  const std::string venv = data_dir() + "/.venv/bin/python";
  const std::string py = ::access(venv.c_str(), X_OK) == 0 ? venv : "python3";
  const std::string probe = shell_quote(py) + " -c 'import matplotlib' >/dev/null 2>&1";
  if (std::system(probe.c_str()) != 0)
    throw IoError("--plot needs python with matplotlib (tried " + py +
                  "): run scripts/setup.sh, or pip install matplotlib");
  return py;
}

void draw_plot(const model::Model& model, const decode::BeliefTrace& trace,
               const std::vector<decode::DecodedStep>& steps, const std::vector<LabelSample>& labels,
               const std::string& png, const std::string& python) {
  const std::string csv = offline::format_plot_csv(model, trace, steps, labels);
  char tmpl[] = "/tmp/cfid-plot-XXXXXX";
  const int fd = ::mkstemp(tmpl);
  if (fd < 0) throw IoError("--plot: cannot create a temporary file in /tmp");
  ::close(fd);
  const std::string data = tmpl;
  write_file_atomically(data, csv);
  const std::string cmd = shell_quote(python) + " " +
                          shell_quote(data_dir() + "/tools/plot_identify.py") + " " +
                          shell_quote(data) + " " + shell_quote(png);
  const int rc = std::system(cmd.c_str());
  std::remove(data.c_str());
  if (rc != 0) throw IoError("--plot: tools/plot_identify.py failed (exit " + std::to_string(rc) + ")");
}

int run_identify(const Args& args) {
  return cli::run_guarded("cfid identify", [&]() {
    cli::ArgParser p("cfid identify",
                "cfid identify (--model M.cfm | --task TASK.yaml) --demo D.csv|D.lcmlog --plan P.yaml "
                "[--beliefs B.csv] [--plot P.png] [--labels L.csv] [--decoder paper|viterbi|fixed-lag] "
                "[--motion D.motion.csv] [--config estimator.yaml] [--particles N] [--seed N] "
                "[--estimate-grip] [--quiet]");
    add_identify_options(p);
    p.option("demo", "demonstration: demo CSV or LCM log (channel --channel, cfid.wrench_t)");
    p.option("channel", "LCM log channel of the wrenches", "FT_WRENCH");
    p.option("motion", "B's pose in the robot's base frame on the wrench's clock "
                       "(t,px,py,pz,qw,qx,qy,qz): the motion as a second witness");
    p.option("plan", "plan file to write (cfid-plan/1, atomic)");
    p.option("beliefs", "per-sample beliefs CSV to write: t, p_none, p per CF");
    p.option("plot", "PNG to draw: wrench, beliefs, identified sequence (and labels)");
    p.option("labels", "true labels (t,cf) to draw beside the identified sequence and to score");
    p.option("label-shift", "seconds added to every label time (a log's times count from its first "
                            "event; labels may count from elsewhere)", "0");
    p.option("decoder", "sequence decoder: paper, viterbi or fixed-lag (default: the config's)");
    p.flag("estimate-grip",
           "estimate the grip offset from a first identification (filter.grip_sigma_position: "
           "the prior), then identify the corrected demonstration; beliefs and plot show that run");
    p.flag("quiet", "no progress on stderr (the model build's stages, the filter)");
    if (!p.parse(args)) return kExitOk;
    if (!p.has("demo")) throw InputError("cfid identify: --demo is required");
    if (!p.has("plan")) throw InputError("cfid identify: --plan is required");

    // Everything is read and checked before the filter runs.
    offline::IdentifyConfig config = identify_config(p);
    std::optional<decode::Method> method;
    if (p.has("decoder")) method = decode::parse_method(p.get("decoder"), "--decoder");
    config.need_similarity = method == decode::Method::kPaper;
    // Progress on stderr (stdout carries the results): a bar with the time left on a
    // terminal, plain lines otherwise; stages under a second show nothing.
    const bool quiet = p.has("quiet");
    model::ProgressPrinter printer(stderr, isatty(STDERR_FILENO) != 0);
    model::StageFn stage;
    if (!quiet) stage = [&](const std::string& name, long done, long total) { printer(name, done, total); };
    offline::IdentifySetup setup = offline::load_identify_setup(
        config,
        [quiet](const std::string& line) {
          if (!quiet) std::fprintf(stderr, "%s\n", line.c_str());
        },
        stage);
    if (method) setup.decoder.method = *method;
    offline::DemoReadReport read_report;
    auto samples = offline::read_demo(p.get("demo"), p.get("channel"), &read_report, &setup.filter);
    std::vector<MotionSample> motion;
    if (p.has("motion")) motion = read_motion_csv(p.get("motion"));
    std::vector<LabelSample> labels;
    if (p.has("labels")) labels = read_labels_csv(p.get("labels"));
    const double label_shift = p.get_double("label-shift");
    if (!std::isfinite(label_shift))
      throw InputError("--label-shift: expected a finite number of seconds");
    for (auto& l : labels) l.t += label_shift;
    for (const auto& l : labels)
      if (l.cf != "none" && setup.model.find_cf(l.cf) < 0)
        throw InputError(p.get("labels") + ": CF '" + l.cf + "' is not in the model");
    const std::string python = p.has("plot") ? plotting_python() : std::string();

    setup.filter = offline::at_input_rate(setup.filter, samples);
    if (p.has("estimate-grip")) {
      offline::GripCorrection g = offline::correct_grip_offset(setup.model, setup.filter, setup.decoder, samples);
      if (g.grip.ok) {
        const Eigen::Vector3d mm = 1e3 * g.grip.offset, se = 1e3 * g.grip.sigma;
        if (setup.model.wrench_dim() == 3)  // planar: x, y only (z moves no planar torque)
          std::printf("grip offset: x %+.2f y %+.2f mm (standard error %.2f %.2f mm)", mm.x(),
                      mm.y(), se.x(), se.y());
        else
          std::printf("grip offset: x %+.2f y %+.2f z %+.2f mm (standard error %.2f %.2f %.2f mm)",
                      mm.x(), mm.y(), mm.z(), se.x(), se.y(), se.z());
        std::printf(", from %d samples; residual off the contact spans %.2f -> %.2f (1: sensor "
                    "noise alone)\n", g.grip.samples, g.grip.rms_before, g.grip.rms_after);
      }
      else if (g.grip.too_far)
        std::printf("grip offset: %.1f mm is beyond 3 times the prior filter.grip_sigma_position "
                    "(%.1f mm): a misidentified step, not the grip; not corrected\n",
                    1e3 * g.grip.offset.norm(), 1e3 * setup.filter.grip_sigma_position);
      else
        std::printf("grip offset: not estimated (%d samples of single-contact steps, %d needed); "
                    "not corrected\n", g.grip.samples, offline::kMinGripSamples);
      samples = std::move(g.samples);
      setup.filter = g.params;
    }
    const auto filter = filter::make_filter(setup.model, setup.filter);
    if (!quiet) std::fprintf(stderr, "%s\n", filter->memory().describe().c_str());
    offline::SampleProgressFn filter_progress;
    if (!quiet) filter_progress = [&](long done, long total) { printer("filter", done, total); };
    const decode::BeliefTrace trace =
        offline::run_filter(*filter, samples, p.has("motion") ? &motion : nullptr, filter_progress);
    const auto steps = decode::decode(trace, setup.model, setup.decoder);
    const plan::Plan plan = planner_export::make_plan(
        setup.model, steps, std::filesystem::path(p.get("demo")).filename().string(),
        decode::to_string(setup.decoder.method));
    plan::write_plan(plan, p.get("plan"));
    if (p.has("beliefs"))
      write_file_atomically(p.get("beliefs"), offline::format_beliefs_csv(trace, setup.model));

    const auto& c = filter->counters();
    std::printf("samples: %zu (%llu in contact, %llu invalid skipped of which %llu implausible, %llu resamples, "
                "%llu restarts)\n",
                samples.size(), static_cast<unsigned long long>(c.in_contact),
                static_cast<unsigned long long>(c.invalid), static_cast<unsigned long long>(c.implausible),
                static_cast<unsigned long long>(c.resamples),
                static_cast<unsigned long long>(c.restarts));
    if (read_report.decode_errors || read_report.out_of_order || read_report.invalid)
      std::printf("log: %zu events, %zu malformed, %zu out of order, %zu invalid of which %zu implausible (skipped)\n",
                  read_report.events, read_report.decode_errors, read_report.out_of_order, read_report.invalid,
                  read_report.implausible);
    for (const auto& problem : read_report.problems) std::fprintf(stderr, "%s\n", problem.c_str());
    std::printf("identified (%s):", decode::to_string(setup.decoder.method));
    for (const auto& s : steps) std::printf(" [%s]", setup.model.cfs[s.cf].name.c_str());
    std::printf("\n");
    if (!labels.empty()) {
      const decode::Truth truth = decode::truth_from_labels(labels);
      const decode::Scores sc = decode::score_plan(steps, setup.model, labels, truth);
      std::printf("labelled:  ");
      for (const auto& s : truth.sequence) std::printf(" [%s]", s.c_str());
      std::printf("\nframe accuracy %.3f, exact sequence %s, edit distance %d, boundary error %.0f ms\n",
                  sc.frame_accuracy, sc.exact_sequence ? "yes" : "no", sc.edit_distance,
                  1e3 * sc.boundary_error_s);
    }
    std::printf("plan: %s\n", p.get("plan").c_str());
    if (p.has("beliefs")) std::printf("beliefs: %s\n", p.get("beliefs").c_str());
    if (p.has("plot")) {
      draw_plot(setup.model, trace, steps, labels, p.get("plot"), python);
      std::printf("plot: %s\n", p.get("plot").c_str());
    }
    return kExitOk;
  });
}

}  // namespace

CFID_COMMAND("identify", "identify the CF sequence of a demonstration: plan, beliefs, plot",
             run_identify);

}  // namespace cfid::tools
