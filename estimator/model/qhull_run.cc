#include "estimator/model/qhull_run.h"

#include <cstdlib>

namespace cfid::model {

QhullRun::QhullRun(int dim, std::vector<double>& coords, const char* options)
    : qh_(std::make_unique<qhT>()) {
  err_ = open_memstream(&err_text_, &err_size_);
  qh_zero(qh_.get(), err_);
  std::string cmd = std::string("qhull ") + options;
  std::vector<char> cmd_buf(cmd.begin(), cmd.end());
  cmd_buf.push_back('\0');
  const int count = static_cast<int>(coords.size() / static_cast<size_t>(dim));
  exit_code_ = qh_new_qhull(qh_.get(), dim, count, coords.data(), False, cmd_buf.data(),
                            nullptr, err_);
}

QhullRun::~QhullRun() {
  qh_freeqhull(qh_.get(), !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh_.get(), &curlong, &totlong);
  if (err_) fclose(err_);
  std::free(err_text_);
}

std::string QhullRun::message() {
  if (err_) fflush(err_);
  std::string text = err_text_ ? std::string(err_text_, err_size_) : std::string();
  // The first lines say what went wrong; the rest is qhull's option dump.
  const size_t cut = text.find("\n\n");
  if (cut != std::string::npos) text = text.substr(0, cut);
  if (text.size() > 600) text = text.substr(0, 600) + "...";
  return text.empty() ? std::string("qhull exit code ") + std::to_string(exit_code_) : text;
}

std::unique_ptr<QhullRun> run_qhull(int dim, std::vector<double>& coords,
                                    std::initializer_list<const char*> option_sets,
                                    std::string& failure) {
  failure.clear();
  for (const char* options : option_sets) {
    auto run = std::make_unique<QhullRun>(dim, coords, options);
    if (run->ok()) return run;
    if (failure.empty()) failure = run->message();
  }
  return nullptr;
}

}  // namespace cfid::model
