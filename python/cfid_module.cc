// The `cfid` Python module (pybind11): the offline pipeline for analysis in notebooks. It runs
// the same library calls as `cfid identify` (estimator/offline/identify.h: the set-up, the
// filter over the samples; the decoder; planner_export's plan) on a numpy array instead of a
// file, and reads and checks plans (plan/). Errors of the input are ValueError naming it.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/errors.h"
#include "estimator/decode/decoder.h"
#include "estimator/filter/filter.h"
#include "estimator/model/model_file.h"
#include "estimator/offline/demo_input.h"
#include "estimator/offline/identify.h"
#include "plan/check.h"
#include "plan/plan_file.h"
#include "planner_export/make_plan.h"

namespace py = pybind11;
using namespace cfid;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// An (N, 7) array of t, fx, fy, fz, tx, ty, tz (a demo CSV's columns) as samples; the times
// must be finite and increase, the wrenches finite.
std::vector<WrenchSample> samples_of(const Array& a) {
  if (a.ndim() != 2 || a.shape(1) != 7)
    throw py::value_error("wrenches: expected an (N, 7) array of t, fx, fy, fz, tx, ty, tz, got shape (" +
                          std::to_string(a.ndim() > 0 ? a.shape(0) : 0) +
                          (a.ndim() > 1 ? ", " + std::to_string(a.shape(1)) : std::string()) + ")");
  const auto r = a.unchecked<2>();
  std::vector<WrenchSample> out(static_cast<size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    WrenchSample& s = out[static_cast<size_t>(i)];
    s.t = r(i, 0);
    for (int c = 0; c < 6; ++c) s.w[c] = r(i, c + 1);
    for (int c = 0; c < 7; ++c)
      if (!std::isfinite(r(i, c)))
        throw py::value_error("wrenches: row " + std::to_string(i) + ", column " + std::to_string(c) +
                              ": not a finite number");
    if (i > 0 && !(s.t > out[static_cast<size_t>(i - 1)].t))
      throw py::value_error("wrenches: row " + std::to_string(i) + ": time " + std::to_string(s.t) +
                            " does not increase");
  }
  if (out.empty()) throw py::value_error("wrenches: no samples");
  return out;
}

py::dict step_dict(const plan::Step& s) {
  py::dict d;
  d["cf"] = s.cf;
  d["contacts"] = s.contacts;
  d["t_start"] = s.t_start;
  d["t_end"] = s.t_end;
  d["confidence"] = s.confidence;
  d["wrench_mean"] = std::vector<double>(s.wrench_mean.data(), s.wrench_mean.data() + 6);
  d["gaps"] = s.gaps;
  return d;
}

// What `identify` returns: the plan, its steps as dicts, and the per-sample beliefs.
struct Identification {
  plan::Plan plan;
  decode::BeliefTrace trace;
  std::vector<std::string> cf_names;
};

// The model, the estimator config and the decoder, read and checked once (as `cfid identify`
// does), for any number of demonstrations.
class Identifier {
 public:
  Identifier(const std::string& model_path, const std::string& config_path, std::optional<long> particles,
             std::optional<long long> seed, std::optional<std::string> decoder) {
    offline::IdentifyConfig c;
    c.model_path = model_path;
    c.config_path = config_path;
    if (particles) c.particles = *particles;
    if (seed) {
      if (*seed < 0) throw InputError("seed: must be >= 0");
      c.seed = *seed;
    }
    std::optional<decode::Method> method;
    if (decoder) method = decode::parse_method(*decoder, "decoder");
    c.need_similarity = method == decode::Method::kPaper;
    setup_ = offline::load_identify_setup(c);
    if (method) setup_.decoder.method = *method;
  }

  Identification identify(const Array& wrenches, const std::string& source) const {
    const std::vector<WrenchSample> samples = samples_of(wrenches);
    const filter::FilterParams fp = offline::at_input_rate(setup_.filter, samples);
    const auto filter = filter::make_filter(setup_.model, fp);
    Identification out;
    {
      py::gil_scoped_release release;  // the filter runs for seconds; other threads may go on
      out.trace = offline::run_filter(*filter, samples);
    }
    const auto steps = decode::decode(out.trace, setup_.model, setup_.decoder);
    out.plan = planner_export::make_plan(setup_.model, steps, source, decode::to_string(setup_.decoder.method));
    for (const auto& cf : setup_.model.cfs) out.cf_names.push_back(cf.name);
    return out;
  }

  const model::Model& model() const { return setup_.model; }
  std::string decoder() const { return decode::to_string(setup_.decoder.method); }

 private:
  offline::IdentifySetup setup_;
};

py::array_t<double> beliefs_of(const decode::BeliefTrace& t) {
  py::array_t<double> a({static_cast<py::ssize_t>(t.size()), static_cast<py::ssize_t>(t.n_cf)});
  std::copy(t.p.begin(), t.p.end(), a.mutable_data());
  return a;
}

py::array_t<double> vector_array(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

}  // namespace

PYBIND11_MODULE(cfid, m) {
  m.doc() = "cfid: contact formation identification, the offline pipeline (docs/running.md, \"Python\")";
  // cfid's input errors (a bad file, key or value, named with its place) are ValueError; a
  // file that cannot be read or written is OSError.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });

  py::class_<model::Model>(m, "Model", "a contact model (.cfm), read with load_model")
      .def_property_readonly("task", [](const model::Model& x) { return x.task.name; })
      .def_property_readonly("dim", [](const model::Model& x) { return x.task.dim; })
      .def_property_readonly("hash", [](const model::Model& x) { return x.hash; })
      .def_property_readonly("n_cf", &model::Model::n_cf)
      .def_property_readonly("cf_names",
                             [](const model::Model& x) {
                               std::vector<std::string> names;
                               for (const auto& cf : x.cfs) names.push_back(cf.name);
                               return names;
                             })
      .def("find_cf", &model::Model::find_cf, py::arg("name"), "index of a CF by its name, -1 when none")
      .def("__repr__", [](const model::Model& x) {
        return "<cfid.Model " + x.task.name + ", " + std::to_string(x.n_cf()) + " CFs, hash " +
               x.hash.substr(0, 12) + ">";
      });
  m.def("load_model", &model::load_model, py::arg("path"), "read a model file (.cfm)");

  py::class_<plan::Plan>(m, "Plan", "a plan (cfid-plan/1): read_plan, or Identification.plan")
      .def_readonly("task", &plan::Plan::task)
      .def_readonly("model_hash", &plan::Plan::model_hash)
      .def_readonly("source", &plan::Plan::source)
      .def_readonly("created", &plan::Plan::created)
      .def_readonly("method", &plan::Plan::method)
      .def_readonly("truncated", &plan::Plan::truncated)
      .def_property_readonly("steps",
                             [](const plan::Plan& p) {
                               py::list steps;
                               for (const auto& s : p.steps) steps.append(step_dict(s));
                               return steps;
                             })
      .def("to_yaml", &plan::format_plan, "the plan file's text")
      .def("write", [](const plan::Plan& p, const std::string& path) { plan::write_plan(p, path); },
           py::arg("path"), "write the plan file (atomically)");
  m.def("read_plan", &plan::read_plan, py::arg("path"), "read a plan file (cfid-plan/1)");
  m.def("check_plan", &plan::check_plan, py::arg("plan"), py::arg("model"), py::arg("no_contact_gap_s") = 0.0015,
        "the plan's problems against the model (`cfid plan check`); empty when it is valid");
  m.def("read_demo",
        [](const std::string& path) {
          const auto samples = offline::read_demo(path);
          py::array_t<double> a({static_cast<py::ssize_t>(samples.size()), static_cast<py::ssize_t>(7)});
          auto w = a.mutable_unchecked<2>();
          for (size_t i = 0; i < samples.size(); ++i) {
            w(static_cast<py::ssize_t>(i), 0) = samples[i].t;
            for (int c = 0; c < 6; ++c) w(static_cast<py::ssize_t>(i), c + 1) = samples[i].w[c];
          }
          return a;
        },
        py::arg("path"), "a demonstration (demo CSV or LCM log) as an (N, 7) array: t, fx, fy, fz, tx, ty, tz");

  py::class_<Identification>(m, "Identification", "what Identifier.identify returns")
      .def_readonly("plan", &Identification::plan)
      .def_property_readonly("steps",
                             [](const Identification& r) {
                               py::list steps;
                               for (const auto& s : r.plan.steps) steps.append(step_dict(s));
                               return steps;
                             })
      .def_property_readonly("t", [](const Identification& r) { return vector_array(r.trace.t); })
      .def_property_readonly("beliefs", [](const Identification& r) { return beliefs_of(r.trace); },
                             "(N, n_cf): the belief of each CF (columns in cf_names' order) per sample")
      .def_property_readonly("p_none", [](const Identification& r) { return vector_array(r.trace.p_none); })
      .def_readonly("cf_names", &Identification::cf_names);

  py::class_<Identifier>(m, "Identifier",
                         "the model and the estimator config, read once; identify() per demonstration")
      .def(py::init<const std::string&, const std::string&, std::optional<long>, std::optional<long long>,
                    std::optional<std::string>>(),
           py::arg("model"), py::arg("config") = "", py::arg("particles") = py::none(),
           py::arg("seed") = py::none(), py::arg("decoder") = py::none(),
           "model: a .cfm file; config: estimator.yaml (\"\": the built-in defaults); particles, seed "
           "and decoder (paper, viterbi, fixed-lag) override the config's")
      .def("identify", &Identifier::identify, py::arg("wrenches"), py::arg("source") = "python",
           "the filter and the decoder over an (N, 7) array of t, fx, fy, fz, tx, ty, tz; `source` "
           "is the plan's source")
      .def_property_readonly("model", &Identifier::model, py::return_value_policy::reference_internal)
      .def_property_readonly("decoder", &Identifier::decoder);
}
