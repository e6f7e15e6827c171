// `cfid model build|show`: the contact model from a task file, and views of a model file.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "common/atomic_file.h"
#include "common/cli/args.h"
#include "common/cli/run_guarded.h"
#include "common/errors.h"
#include "estimator/model/model_builder.h"
#include "estimator/model/model_cache.h"
#include "estimator/model/model_file.h"
#include "estimator/model/model_show.h"
#include "estimator/model/progress.h"
#include "estimator/model/task.h"
#include "tools/command.h"

namespace cfid::tools {
namespace {

int model_build(const Args& args) {
  cli::ArgParser p("cfid model build",
              "cfid model build TASK.yaml -o MODEL.cfm [--poses N] [--voxel-size M] [--seed N] "
              "[--similarity auto|on|off] [--cache-dir DIR] [--quiet]");
  p.positional("TASK.yaml", "task file (cfid-task/1)");
  p.option("o", "model file to write (.cfm)");
  p.option("poses", "pose samples per CF (n_x; 0: 96 in dim 2, 24 in dim 3)", "0");
  p.option("voxel-size", "voxel edge of A in m (0: the task's, or from the geometry's scale)", "0");
  p.option("seed", "seed of the pose sampling", "1");
  p.option("similarity", "the similarity index, read by the paper decoder only: auto (2D on, "
                         "3D off: two thirds of a 3D build), on, off", "auto");
  p.option("cache-dir", "reuse (or fill) the model cache of `cfid identify --task` in DIR; "
                        "default build params only");
  p.flag("quiet", "no progress lines");
  if (!p.parse(args)) return kExitOk;
  if (!p.has("o")) throw InputError("cfid model build: -o MODEL.cfm is required");
  const std::string task_path = p.positionals()[0];
  const std::string out = p.get("o");
  model::BuildParams bp;
  bp.poses_per_cf = static_cast<int>(p.get_int("poses"));
  bp.voxel_size = p.get_double("voxel-size");
  bp.seed = static_cast<uint64_t>(p.get_int("seed"));
  const std::string similarity = p.get("similarity");
  if (similarity == "auto") bp.similarity = model::SimilarityMode::kAuto;
  else if (similarity == "on") bp.similarity = model::SimilarityMode::kOn;
  else if (similarity == "off") bp.similarity = model::SimilarityMode::kOff;
  else throw InputError("cfid model build: '--similarity " + similarity + "': expected auto, on or off");
  if (bp.poses_per_cf < 0 || bp.poses_per_cf > 10000)
    throw InputError("cfid model build: '--poses' must be in 0..10000");
  if (bp.voxel_size < 0) throw InputError("cfid model build: '--voxel-size' must be >= 0");
  const bool quiet = p.has("quiet");

  const auto progress = [&](const std::string& line) {
    if (!quiet) {
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    }
  };
  // Within stages: a bar with the time left on a terminal, plain lines otherwise (stderr).
  model::ProgressPrinter printer(stderr, isatty(STDERR_FILENO) != 0);
  model::StageFn stage;
  if (!quiet) stage = [&](const std::string& name, long done, long total) { printer(name, done, total); };
  model::Model m;
  if (p.has("cache-dir")) {
    const model::BuildParams defaults;
    if (bp.poses_per_cf != defaults.poses_per_cf || bp.voxel_size != defaults.voxel_size ||
        bp.seed != defaults.seed)
      throw InputError("cfid model build: '--cache-dir' holds models of the default build params: "
                       "drop --poses, --voxel-size and --seed");
    m = model::load_or_build_model(task_path, p.get("cache-dir"), progress, stage, bp.similarity);
  } else {
    model::Task task = model::load_task(task_path);
    if (!quiet) std::printf("task: %s (dim %d) from %s\n", task.name.c_str(), task.dim, task_path.c_str());
    m = model::build_model(task, bp, progress, stage);
  }
  const auto t_save = std::chrono::steady_clock::now();
  model::save_model(m, out);
  if (!quiet) {
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(out, ec);
    std::printf("file: %.2f MB (%.2f s)\n", ec ? 0.0 : static_cast<double>(bytes) / 1e6,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t_save).count());
  }
  std::printf("wrote %s: %d CFs, hash %s\n", out.c_str(), m.n_cf(), m.hash.c_str());
  return kExitOk;
}

// Runs `dot -Tpng` on a DOT text; the PNG is written atomically.
void render_png(const std::string& dot_text, const std::string& png_path) {
  const std::string tmp_dot = png_path + ".tmp.dot." + std::to_string(getpid());
  const std::string tmp_png = png_path + ".tmp.png." + std::to_string(getpid());
  write_file_atomically(tmp_dot, dot_text);
  pid_t pid = fork();
  if (pid < 0) throw IoError("cannot fork for graphviz");
  if (pid == 0) {
    execlp("dot", "dot", "-Tpng", "-o", tmp_png.c_str(), tmp_dot.c_str(), (char*)nullptr);
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ::unlink(tmp_dot.c_str());
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    ::unlink(tmp_png.c_str());
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
      throw IoError("--png needs graphviz's `dot` (apt-get install graphviz)");
    throw IoError("graphviz `dot` failed to render " + png_path);
  }
  if (::rename(tmp_png.c_str(), png_path.c_str()) != 0) {
    ::unlink(tmp_png.c_str());
    throw IoError(png_path + ": cannot write");
  }
}

int model_show(const Args& args) {
  cli::ArgParser p("cfid model show", "cfid model show MODEL.cfm [--json] [--dot FILE] [--png FILE] [--force-only]");
  p.positional("MODEL.cfm", "model file");
  p.flag("json", "print the model as JSON instead of the summary");
  p.option("dot", "write the CF graph as Graphviz DOT to FILE ('-' for stdout)");
  p.option("png", "render the CF graph to a PNG FILE (needs graphviz)");
  p.flag("force-only", "shade the graph by gamma_f instead of gamma");
  if (!p.parse(args)) return kExitOk;
  model::Model m = model::load_model(p.positionals()[0]);
  const bool torque = !p.has("force-only");
  if (p.has("json")) {
    std::fputs(model::model_json(m).c_str(), stdout);
  } else if (!(p.has("dot") && p.get("dot") == "-")) {
    std::fputs(model::model_summary(m).c_str(), stdout);
  }
  if (p.has("dot")) {
    if (p.get("dot") == "-") {
      std::fputs(model::model_dot(m, torque).c_str(), stdout);
    } else {
      write_file_atomically(p.get("dot"), model::model_dot(m, torque));
      std::fprintf(stderr, "wrote %s\n", p.get("dot").c_str());
    }
  }
  if (p.has("png")) {
    render_png(model::model_dot(m, torque), p.get("png"));
    std::fprintf(stderr, "wrote %s\n", p.get("png").c_str());
  }
  return kExitOk;
}

int run_model(const Args& args) {
  return cli::run_guarded("cfid model", [&]() -> int {
    if (args.empty() || args[0] == "--help" || args[0] == "-h") {
      std::printf("usage: cfid model build TASK.yaml -o MODEL.cfm [options]\n"
                  "       cfid model show MODEL.cfm [--json] [--dot FILE] [--png FILE]\n");
      return args.empty() ? kExitBadInput : kExitOk;
    }
    Args rest(args.begin() + 1, args.end());
    if (args[0] == "build") return model_build(rest);
    if (args[0] == "show") return model_show(rest);
    throw InputError("cfid model: unknown subcommand '" + args[0] + "' (build, show)");
  });
}

}  // namespace

CFID_COMMAND("model", "build a contact model from a task file; show a model file", run_model);

}  // namespace cfid::tools
