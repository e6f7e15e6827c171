#include "estimator/process/estimator.h"

#include <cfid/object_pose_t.hpp>

#include <pthread.h>
#include <signal.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <cfid/wrench_t.hpp>

#include "common/demand.h"
#include "common/errors.h"
#include "common/realtime.h"
#include "estimator/decode/path_wire.h"
#include "lcmtypes/wire_check.h"

namespace cfid::process {
namespace {

int64_t mono_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

int64_t wall_utime() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

constexpr size_t kErrorCapacity = 255;
constexpr size_t kDecoderNameCapacity = 31;
constexpr size_t kPathModelSlots = 16;  // CF_PATH and CF_MODEL: rare, but large

size_t mib_text(char* buf, size_t n, size_t bytes) {
  return static_cast<size_t>(std::snprintf(buf, n, "%.2f MiB", bytes / (1024.0 * 1024.0)));
}

std::string mib(size_t bytes) {
  char buf[64];
  mib_text(buf, sizeof buf, bytes);
  return buf;
}

template <typename Matrix>
size_t matrix_bytes(const Matrix& m) {
  return static_cast<size_t>(m.size()) * sizeof(typename Matrix::Scalar);
}

// Message objects with their containers at the largest size they will have.
cfid::cf_belief_t sized_belief(const model::Model& m) {
  cfid::cf_belief_t b{};
  b.model_hash = m.hash;
  b.n_cf = m.n_cf();
  b.probability.assign(m.n_cf(), 0.f);
  return b;
}

cfid::cf_status_t sized_status(const model::Model& m) {
  cfid::cf_status_t s{};
  s.model_hash = m.hash;
  s.last_error.assign(kErrorCapacity, ' ');
  return s;
}

cfid::cf_path_t sized_path(const model::Model& m, const ProcessParams& p) {
  cfid::cf_path_t path{};
  path.model_hash = m.hash;
  path.decoder.assign(kDecoderNameCapacity, ' ');
  path.n_steps = p.path_max_steps;
  path.steps.resize(p.path_max_steps);
  return path;
}

cfid::cf_model_t model_message(const model::Model& m) {
  cfid::cf_model_t msg{};
  msg.model_hash = m.hash;
  msg.task = m.task.name;
  msg.dim = m.task.dim;
  msg.n_cf = m.n_cf();
  for (const auto& cf : m.cfs) msg.cf_names.push_back(cf.name);
  for (int i = 0; i < m.n_cf(); ++i) {
    for (int j : m.cfs[i].neighbours) {
      if (j < 0 || j >= m.n_cf() || j == i) continue;
      const int a = std::min(i, j), b = std::max(i, j);
      bool seen = false;
      for (size_t k = 0; k < msg.edge_from.size(); ++k)
        seen = seen || (msg.edge_from[k] == a && msg.edge_to[k] == b);
      if (!seen) msg.edge_from.push_back(a), msg.edge_to.push_back(b);
    }
  }
  msg.n_edges = static_cast<int32_t>(msg.edge_from.size());
  return msg;
}

size_t round_up(size_t n) { return (n + 63) / 64 * 64; }

size_t belief_status_slot_bytes(const model::Model& m) {
  return round_up(std::max<size_t>(sized_belief(m).getEncodedSize(), sized_status(m).getEncodedSize()));
}

size_t path_model_slot_bytes(const model::Model& m, const ProcessParams& p) {
  return round_up(std::max<size_t>(sized_path(m, p).getEncodedSize(), model_message(m).getEncodedSize()));
}

// The step-time sample per status period: every step at up to twice the nominal rate, a
// uniform sample of them beyond (step_time_stats.h).
size_t step_time_slots(const ProcessParams& p) {
  return std::max<size_t>(64, static_cast<size_t>(2 * p.nominal_rate_hz / p.status_rate_hz));
}

}  // namespace

size_t model_bytes(const model::Model& m) {
  size_t n = sizeof(model::Model) + m.task.name.size() + m.hash.size();
  auto cone = [](const model::WrenchCone& c) {
    return matrix_bytes(c.generators) + matrix_bytes(c.facets) + matrix_bytes(c.complement);
  };
  for (const auto& cf : m.cfs) {
    n += sizeof(cf) + cf.name.capacity() + cf.neighbours.capacity() * sizeof(int) + cone(cf.resulting_cone);
    for (const auto& c : cf.contacts) n += sizeof(c) + c.capacity();
    for (const auto& p : cf.poses)
      n += sizeof(p) + p.contacts.capacity() * sizeof(model::ContactPoint) +
           p.neighbours.capacity() * sizeof(int) + cone(p.cone);
  }
  n += matrix_bytes(m.gamma_f) + matrix_bytes(m.gamma) + matrix_bytes(m.gamma_iou);
  return n;
}

std::string MemoryPlan::describe() const {
  return "memory: " + mib(total) + " of a " + mib(budget) + " budget (filter " + mib(filter) +
         ", model " + mib(model) + ", input ring " + mib(input_ring) + ", output rings " +
         mib(output_rings) + ", decoder " + mib(decoder) + ", messages " + mib(messages) + ")";
}

MemoryPlan plan_memory(const model::Model& m, const filter::FilterParams& fp,
                       const ProcessParams& p, size_t decoder_bytes) {
  MemoryPlan plan;
  plan.model = model_bytes(m);
  plan.filter = filter::required_bytes(m, fp);
  plan.input_ring = (static_cast<size_t>(p.ring_capacity) + 1) * sizeof(InputWrench);
  plan.output_rings = static_cast<size_t>(p.out_queue_slots) * belief_status_slot_bytes(m) +
                      kPathModelSlots * path_model_slot_bytes(m, p);
  plan.decoder = decoder_bytes;
  plan.messages = static_cast<size_t>(p.path_max_steps) * sizeof(cfid::cf_path_step_t) +
                  static_cast<size_t>(m.n_cf()) * (sizeof(float) + 64) +
                  step_time_slots(p) * sizeof(float) + 4096;
  plan.total = plan.model + plan.filter + plan.input_ring + plan.output_rings + plan.decoder +
               plan.messages;
  plan.budget = fp.memory_budget;
  return plan;
}

void check_budget(const MemoryPlan& plan) {
  if (plan.total <= plan.budget) return;
  throw BudgetError("memory budget: need " + mib(plan.total) + " (filter " + mib(plan.filter) +
                    ", model " + mib(plan.model) + ", buffers " +
                    mib(plan.input_ring + plan.output_rings + plan.messages) + ", decoder " +
                    mib(plan.decoder) + "), budget " + mib(plan.budget) + " (filter.memory_budget): over by " +
                    mib(plan.total - plan.budget) + " (" + std::to_string(plan.total - plan.budget) +
                    " bytes); lower filter.particles or raise filter.memory_budget");
}

Estimator::Estimator(const model::Model& model, const filter::FilterParams& filter_params,
                     const ProcessParams& params, lcm::LCM& lcm,
                     std::unique_ptr<decode::FixedLagDecoder> decoder)
    : model_(model),
      params_(params),
      filter_params_(filter_params),
      lcm_(lcm),
      decoder_(std::move(decoder)),
      plan_(plan_memory(model, filter_params, params, decoder_ ? decoder_->bytes() : 0)),
      filter_((check_budget(plan_), filter::make_filter(model, filter_params))),
      input_(static_cast<size_t>(params.ring_capacity)),
      belief_status_out_(static_cast<size_t>(params.out_queue_slots), belief_status_slot_bytes(model)),
      path_model_out_(kPathModelSlots, path_model_slot_bytes(model, params)),
      step_times_(step_time_slots(params)) {
  validate(params_);
  channel_names_[kBelief] = params_.channels.belief;
  channel_names_[kStatus] = params_.channels.status;
  channel_names_[kPath] = params_.channels.path;
  channel_names_[kModel] = params_.channels.model;

  belief_msg_ = sized_belief(model_);
  status_msg_ = sized_status(model_);
  status_msg_.last_error.clear();  // capacity stays
  status_msg_.queue_capacity = params_.ring_capacity;
  status_msg_.particles = filter_->particles();
  status_msg_.memory_budget = static_cast<int64_t>(plan_.budget);
  status_msg_.memory_in_use = static_cast<int64_t>(plan_.total);
  model_msg_ = model_message(model_);
  no_belief_ = Eigen::VectorXd::Zero(model_.n_cf());
  path_msg_ = sized_path(model_, params_);
  path_msg_.run_id = wall_utime();  // this run; a restarted estimator has another
  path_msg_.decoder.assign(decoder_ ? decode::to_string(decode::Method::kFixedLag) : "none");
  if (path_msg_.decoder.size() > kDecoderNameCapacity) path_msg_.decoder.resize(kDecoderNameCapacity);
  path_msg_.steps.clear();  // capacity stays
  path_msg_.n_steps = 0;

  status_period_ns_ = static_cast<int64_t>(1e9 / params_.status_rate_hz);
  model_period_ns_ = static_cast<int64_t>(1e9 / params_.model_rate_hz);
  path_period_ns_ = static_cast<int64_t>(1e9 / params_.path_refresh_hz);
  max_backlog_ns_ = static_cast<int64_t>(params_.max_backlog_ms * 1e6);
  stale_timeout_ns_ = static_cast<int64_t>(params_.stale_timeout_s * 1e9);
  if (decoder_)
    flush_after_ns_ = std::max<int64_t>(stale_timeout_ns_, static_cast<int64_t>(
                                                               decoder_->lag_samples() / params_.nominal_rate_hz * 1e9));
  // An engine stepping once per block of samples (filter.decimate) has the block's period for
  // that step; the samples inside a block cost next to nothing.
  deadline_us_ = 1e6 * filter::resolve_decimate(filter_params_, model_.task.dim) /
                 params_.nominal_rate_hz;

  if (!lcm_.good()) throw IoError("LCM: not connected (bad URL, or no multicast route for udpm)");
  lcm::Subscription* sub = lcm_.subscribe(params_.channels.wrench, &Estimator::on_wrench, this);
  if (!sub) throw IoError("LCM: cannot subscribe to " + params_.channels.wrench);
  sub->setQueueCapacity(params_.lcm_queue_capacity);
  subscription_ = sub;
  pose_subscription_ = lcm_.subscribe(params_.channels.object_pose, &Estimator::on_object_pose, this);
  if (!pose_subscription_) throw IoError("LCM: cannot subscribe to " + params_.channels.object_pose);
  pose_subscription_->setQueueCapacity(params_.lcm_queue_capacity);
}

Estimator::~Estimator() {
  if (subscription_) lcm_.unsubscribe(subscription_);
  if (pose_subscription_) lcm_.unsubscribe(pose_subscription_);
}

void Estimator::on_object_pose(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  cfid::object_pose_t msg{};  // fixed size: decoding does not allocate
  if (!wire::decode_checked(rbuf->data, rbuf->data_size, msg)) {
    decode_errors_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  poses_received_.fetch_add(1, std::memory_order_relaxed);
  const Eigen::Vector3d p(msg.position[0], msg.position[1], msg.position[2]);
  const Eigen::Quaterniond q(msg.orientation[0], msg.orientation[1], msg.orientation[2], msg.orientation[3]);
  // A stale or broken pose is no pose: the wrench alone decides its sample.
  if ((msg.status & cfid::object_pose_t::STALE) || !p.allFinite() || !(p.norm() < 1e3) ||
      !(std::abs(q.norm() - 1) < 1e-3)) {
    pose_seq_ = -1;
    return;
  }
  pose_.p = p;
  pose_.q = q.normalized();
  pose_seq_ = msg.seq;
}

void Estimator::on_wrench(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  cfid::wrench_t msg{};  // fixed-size fields only: decoding does not allocate
  // check_wire<wrench_t> is the fingerprint and the size: no allocation either.
  if (!wire::decode_checked(rbuf->data, rbuf->data_size, msg)) {
    decode_errors_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  // Loss is the transport's: every wrench decoded counts, valid for the filter or not.
  wrench_seqs_.add(msg.seq);
  wrenches_lost_.store(wrench_seqs_.lost(), std::memory_order_relaxed);
  InputWrench in;
  in.utime = msg.utime;
  in.seq = msg.seq;
  in.w << msg.force[0], msg.force[1], msg.force[2], msg.torque[0], msg.torque[1], msg.torque[2];
  in.status = msg.status;
  in.received_ns = mono_ns();
  in.recv_utime = rbuf->recv_utime;
  if (pose_seq_ >= 0 && pose_seq_ == msg.seq) {
    in.has_pose = true;
    in.pose = pose_;
    poses_used_.fetch_add(1, std::memory_order_relaxed);
  }
  received_.fetch_add(1, std::memory_order_relaxed);
  last_receipt_ns_.store(in.received_ns, std::memory_order_relaxed);
  input_.push(in);  // a full ring counts an overflow and drops the wrench
  input_bell_.ring();
}

void Estimator::fail_io(const std::string& what) {
  // The receive and the publish thread may both fail: the first one's words are kept, written
  // before io_failed_ releases them to the filter thread.
  if (!io_error_claimed_.exchange(true, std::memory_order_acq_rel)) {
    io_error_ = what;
    io_failed_.store(true, std::memory_order_release);
  }
  input_bell_.ring();
}

void Estimator::receive_loop(bool realtime) {
  try {
    apply_realtime(realtime_for_io(params_, realtime), "cfid-lcm-recv");
  } catch (const std::exception& e) {
    fail_io(std::string("receive thread: ") + e.what());
    return;
  }
  while (!threads_stop_.load(std::memory_order_acquire)) {
    if (lcm_.handleTimeout(20) < 0) {
      fail_io("LCM: receive failed (lcm_handle)");
      return;
    }
  }
}

void Estimator::publish_loop(bool realtime) {
  try {
    apply_realtime(realtime_for_io(params_, realtime), "cfid-lcm-pub");
  } catch (const std::exception& e) {
    fail_io(std::string("publish thread: ") + e.what());
    return;
  }
  for (;;) {
    const uint32_t seen = output_bell_.value();
    bool any = false;
    for (MessageRing* ring : {&belief_status_out_, &path_model_out_}) {
      int channel;
      const uint8_t* data;
      size_t length;
      while (ring->peek(channel, data, length)) {
        if (lcm_.publish(channel_names_[channel], data, static_cast<unsigned>(length)) == 0)
          published_.fetch_add(1, std::memory_order_relaxed);
        else
          publish_errors_.fetch_add(1, std::memory_order_relaxed);
        ring->release();
        any = true;
      }
    }
    if (any) continue;
    if (threads_stop_.load(std::memory_order_acquire)) return;
    output_bell_.wait(seen, 20000000);
  }
}

template <typename Msg>
bool Estimator::enqueue(MessageRing& ring, int channel, const Msg& msg, bool wait_for_room) {
  while (wait_for_room && ring.full() && !io_failed_.load()) {
    output_bell_.ring();
    timespec ts{0, 200000};
    nanosleep(&ts, nullptr);
  }
  uint8_t* slot = ring.begin_write();
  if (!slot) return false;  // counted by the ring; the next message carries newer state
  const int n = msg.encode(slot, 0, static_cast<int>(ring.slot_bytes()));
  CFID_DEMAND(n > 0);  // slots are sized for the largest message at start
  ring.commit(channel, static_cast<size_t>(n));
  output_bell_.ring();
  return true;
}

void Estimator::set_error(const char* text) {
  std::strncpy(error_text_, text, kErrorCapacity);
  error_text_[kErrorCapacity] = '\0';
  status_msg_.last_error.assign(error_text_);  // fits the reserved capacity: no allocation
}

void Estimator::publish_belief(bool stale) {
  belief_msg_.stale = stale;
  enqueue(belief_status_out_, kBelief, belief_msg_);
}

void Estimator::publish_model() {
  model_msg_.utime = std::max(wall_utime(), model_msg_.utime + 1);
  enqueue(path_model_out_, kModel, model_msg_);
}

void Estimator::publish_path(bool wait_for_room) {
  if (!decoder_) return;
  const std::vector<decode::DecodedStep>& steps = decoder_->steps();
  const int n = static_cast<int>(steps.size());
  const int first = std::max(0, n - params_.path_max_steps);
  path_msg_.steps.resize(static_cast<size_t>(n - first));  // within the reserved capacity
  for (int i = first; i < n; ++i) {
    // The decoder's steps onto the wire (planner_export::steps_of reads them back).
    decode::to_wire(steps[static_cast<size_t>(i)], path_msg_.steps[static_cast<size_t>(i - first)]);
  }
  path_msg_.n_steps = n - first;
  path_msg_.first_step = static_cast<int64_t>(decoder_->dropped_steps()) + first;
  path_sent_steps_ = n;
  path_sent_cf_ = n > 0 ? steps.back().cf : -1;
  path_sent_final_ = n > 0 && steps.back().is_final;
  path_dirty_ = false;
  path_msg_.utime = std::max(wall_utime(), path_msg_.utime + 1);  // increasing, whatever the clock does
  path_msg_.t_now = last_input_.utime * 1e-6;
  path_msg_.t_last_contact = decoder_->t_last_contact();
  path_msg_.in_contact = decoder_->in_contact();
  enqueue(path_model_out_, kPath, path_msg_, wait_for_room);
}

void Estimator::publish_status() {
  const int64_t now = mono_ns();
  cfid::cf_status_t& s = status_msg_;
  s.utime = wall_utime();
  const uint64_t received = received_.load(std::memory_order_relaxed);
  const double dt = (now - (last_status_ns_ ? last_status_ns_ : start_ns_)) * 1e-9;
  s.input_rate_hz = dt > 0 ? (received - received_at_last_status_) / dt : 0;
  received_at_last_status_ = received;
  last_status_ns_ = now;
  s.steps = static_cast<int64_t>(steps_);
  s.deadline_misses = static_cast<int64_t>(deadline_misses_);
  s.queue_depth = static_cast<int32_t>(input_.size());
  s.queue_overflows = static_cast<int64_t>(input_.overflows());
  s.stale_input = stale_;
  s.invalid_inputs = static_cast<int64_t>(invalid_);
  s.decode_errors = static_cast<int64_t>(decode_errors_.load(std::memory_order_relaxed));
  s.backlog_dropped = static_cast<int64_t>(backlog_dropped_);
  s.wrenches_lost = static_cast<int64_t>(wrenches_lost_.load(std::memory_order_relaxed));
  step_times_.take(s.step_time_median_us, s.step_time_max_us);
  enqueue(belief_status_out_, kStatus, s);
}

void Estimator::handle(const InputWrench& in) {
  const int64_t t0 = mono_ns();
  char text[kErrorCapacity + 1];
  // Time order: a utime that is negative, does not increase (an NTP step, a second driver, a
  // log played into a live URL) or lies more than wire::kMaxAheadUs ahead of its receipt is
  // skipped, and so is a seq that does not increase unless the input paused longer than the
  // stale timeout first (a restarted driver counts from 1 again). Only wrenches taken set the
  // order.
  {
    const bool increases = !have_order_ || in.utime > order_utime_;  // both >= 0: no overflow below
    const bool restart = have_order_ && increases && (in.utime - order_utime_) > stale_timeout_ns_ / 1000;
    const char* what = wire::utime_problem(in.utime, in.recv_utime);
    if (!what && !increases) what = "utime does not increase";
    if (!what && have_order_ && in.seq <= order_seq_ && !restart) what = "seq does not increase";
    if (what) {
      ++invalid_;
      ++out_of_order_;
      std::snprintf(text, sizeof text, "FT_WRENCH seq %lld utime %lld: %s, skipped",
                    static_cast<long long>(in.seq), static_cast<long long>(in.utime), what);
      set_error(text);
      return;
    }
  }
  last_input_ns_ = in.received_ns;
  const bool was_stale = stale_;
  stale_ = false;  // fresh input resumes by itself
  switch (filter::input_problem(in.w, filter_params_)) {
    case filter::InputProblem::kNone:
      break;
    case filter::InputProblem::kNotFinite:
      ++invalid_;
      std::snprintf(text, sizeof text, "FT_WRENCH seq %lld: NaN or infinite value, skipped",
                    static_cast<long long>(in.seq));
      set_error(text);
      return;
    case filter::InputProblem::kImplausible:
      ++invalid_;
      ++implausible_;
      std::snprintf(text, sizeof text,
                    "FT_WRENCH seq %lld: |f| or |tau| beyond filter.max_force %.6g N / max_torque %.6g N m, skipped",
                    static_cast<long long>(in.seq), filter_params_.max_force, filter_params_.max_torque);
      set_error(text);
      return;
  }
  have_order_ = true;
  order_utime_ = in.utime;
  order_seq_ = in.seq;
  // STALE and INCOMPLETE are held values (the driver's last complete sample), not fresh
  // measurements: never stepped as such.
  constexpr int32_t kUntrusted = cfid::wrench_t::SATURATED | cfid::wrench_t::SENSOR_ERROR |
                                 cfid::wrench_t::INCOMPLETE | cfid::wrench_t::STALE;
  if (params_.skip_flagged && (in.status & kUntrusted)) {
    ++invalid_;
    std::snprintf(text, sizeof text, "FT_WRENCH seq %lld: flagged %s%s%s%s, skipped",
                  static_cast<long long>(in.seq),
                  (in.status & cfid::wrench_t::STALE) ? "STALE " : "",
                  (in.status & cfid::wrench_t::SATURATED) ? "SATURATED " : "",
                  (in.status & cfid::wrench_t::SENSOR_ERROR) ? "SENSOR_ERROR " : "",
                  (in.status & cfid::wrench_t::INCOMPLETE) ? "INCOMPLETE " : "");
    set_error(text);
    return;
  }
  // The input stopped (stale, or a jump in the sensor's clock beyond the stale timeout): the
  // decoder gets one no-contact sample just after the last wrench, so that no plan step
  // spans the dead time (a step of the same CF on both sides shows it in its `gaps`).
  int64_t since_last_us = 0;
  const bool gap = have_input_ && (__builtin_sub_overflow(in.utime, last_input_.utime, &since_last_us) ||
                                   since_last_us > stale_timeout_ns_ / 1000);
  // Not for wrenches the backlog policy dropped: the input did not stop.
  // Not after a flush of the stopped input (housekeeping): its no-contact samples are there.
  if (decoder_ && have_input_ && (was_stale || gap) && !dropped_since_input_ && !flushed_) {
    // 1 ms after it, or halfway to this wrench when that is sooner (a backlog judged stale):
    // the decoder's clock never runs backwards.
    const double last_s = last_input_.utime * 1e-6, now_s = in.utime * 1e-6;
    const double at = std::min(last_s + 1e-3, last_s + 0.5 * (now_s - last_s));
    if (at > last_s && at < now_s && decoder_->push(at, no_belief_, 1.0, false, Wrench::Zero()))
      path_dirty_ = true;
  }
  flushed_ = false;
  last_input_ = in;
  have_input_ = true;
  dropped_since_input_ = false;
  const filter::StepStatus st = filter_->step(in.w, in.has_pose ? &in.pose : nullptr);
  const int64_t t1 = mono_ns();
  ++steps_;
  const float step_us = static_cast<float>((t1 - t0) * 1e-3);

  const Eigen::VectorXd& belief = filter_->cf_belief();
  belief_msg_.utime = in.utime;
  belief_msg_.wrench_seq = in.seq;
  for (int j = 0; j < belief_msg_.n_cf; ++j) belief_msg_.probability[j] = static_cast<float>(belief[j]);
  belief_msg_.p_none = static_cast<float>(filter_->p_none());
  belief_msg_.most_likely = st.most_likely;
  belief_msg_.effective_sample_size = static_cast<float>(st.ess);
  belief_msg_.step_time_us = step_us;
  publish_belief(false);
  have_belief_ = true;

  // (A wrench not after the flushed samples cannot go to the decoder: its clock never runs back.)
  if (decoder_ && in.utime * 1e-6 > decoder_until_s_ &&
      decoder_->push(in.utime * 1e-6, belief, filter_->p_none(), st.in_contact, in.w)) {
    // A new step, another CF or a step becoming final goes out now; an open step that only
    // grows is refreshed with the status (the decoder reports every decided sample).
    const std::vector<decode::DecodedStep>& steps = decoder_->steps();
    const int n = static_cast<int>(steps.size());
    const int last_cf = n > 0 ? steps.back().cf : -1;
    const bool last_final = n > 0 && steps.back().is_final;
    if (n != path_sent_steps_ || last_cf != path_sent_cf_ || last_final != path_sent_final_)
      publish_path(false);
    else
      path_dirty_ = true;
  }
  // The whole step (filter, CF_BELIEF, decoder, CF_PATH) for CF_STATUS and the deadline;
  // CF_BELIEF's step_time_us is the filter's part.
  const double whole_us = (mono_ns() - t0) * 1e-3;
  step_times_.add(static_cast<float>(whole_us));
  if (whole_us > deadline_us_) ++deadline_misses_;
}

int64_t Estimator::last_receipt() const {
  return std::max(last_receipt_ns_.load(std::memory_order_relaxed), start_ns_);
}

bool Estimator::drop_if_backlogged(const InputWrench& in, int64_t now) {
  if (max_backlog_ns_ <= 0 || now - in.received_ns <= max_backlog_ns_) return false;
  ++backlog_dropped_;
  dropped_since_input_ = true;
  char text[kErrorCapacity + 1];
  std::snprintf(text, sizeof text,
                "FT_WRENCH seq %lld: queued %.1f ms, beyond process.max_backlog_ms %.1f: dropped (%llu so far)",
                static_cast<long long>(in.seq), (now - in.received_ns) * 1e-6, params_.max_backlog_ms,
                static_cast<unsigned long long>(backlog_dropped_));
  set_error(text);
  return true;
}

void Estimator::housekeeping(int64_t now) {
  const uint64_t decode_errors = decode_errors_.load(std::memory_order_relaxed);
  if (decode_errors != last_decode_errors_seen_) {
    char text[kErrorCapacity + 1];
    std::snprintf(text, sizeof text, "%s: %llu message(s) failed to decode as cfid.wrench_t, skipped",
                  params_.channels.wrench.c_str(), static_cast<unsigned long long>(decode_errors));
    set_error(text);
    last_decode_errors_seen_ = decode_errors;
  }
  const int64_t since = last_receipt();
  // The input stopped out of contact for the decoder's lag: no sample will come to decide
  // what is pending, so the decoder gets the lag's worth of no-contact samples after the last
  // wrench, as finish() would decide them, and the steps become final now (CF_PATH shows it;
  // the exporter can end the demonstration). Resumable: the next wrench continues after them.
  if (stale_ && decoder_ && have_input_ && !flushed_ && !decoder_->in_contact() &&
      now - since > flush_after_ns_) {
    const double dt = 1.0 / params_.nominal_rate_hz;
    const double t0 = last_input_.utime * 1e-6;
    bool changed = false;
    for (int k = 1; k <= decoder_->lag_samples() + 1; ++k)
      changed = decoder_->push(t0 + k * dt, no_belief_, 1.0, false, Wrench::Zero()) || changed;
    decoder_until_s_ = t0 + (decoder_->lag_samples() + 1) * dt;
    flushed_ = true;
    if (changed) publish_path(false);
  }
  if (!stale_ && now - since > stale_timeout_ns_ && input_.empty()) {  // a backlog is not stale
    stale_ = true;
    if (have_belief_) publish_belief(true);  // the belief is held
    next_stale_belief_ns_ = now + status_period_ns_;
  } else if (stale_ && have_belief_ && now >= next_stale_belief_ns_) {
    publish_belief(true);
    next_stale_belief_ns_ = now + status_period_ns_;
  }
  if (now >= next_path_ns_) {
    publish_path(false);  // unchanged or not: a lost CF_PATH is recovered, t_now advances
    next_path_ns_ = std::max(next_path_ns_ + path_period_ns_, now - path_period_ns_ / 2);
  }
  if (now >= next_status_ns_) {
    if (path_dirty_) publish_path(false);
    publish_status();
    next_status_ns_ = std::max(next_status_ns_ + status_period_ns_, now - status_period_ns_ / 2);
  }
  if (now >= next_model_ns_) {
    publish_model();
    next_model_ns_ = std::max(next_model_ns_ + model_period_ns_, now - model_period_ns_ / 2);
  }
}

RunReport Estimator::run(const std::atomic<bool>& stop, bool realtime) {
  apply_realtime(realtime_for_filter(params_, realtime), "cfid-filter");
  start_ns_ = mono_ns();
  next_status_ns_ = start_ns_ + status_period_ns_;
  next_model_ns_ = start_ns_ + model_period_ns_;
  next_path_ns_ = start_ns_ + path_period_ns_;
  publish_model();  // at start

  // The LCM threads never see SIGINT / SIGTERM (a signal must not fail lcm_handle with EINTR);
  // the filter thread gets them and its waits return early.
  sigset_t block, previous;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &block, &previous);
  std::thread publisher([this, realtime] { publish_loop(realtime); });
  std::thread receiver([this, realtime] { receive_loop(realtime); });
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);

  while (!stop.load(std::memory_order_acquire) && !io_failed_.load(std::memory_order_acquire)) {
    const uint32_t seen = input_bell_.value();
    InputWrench in;
    if (input_.pop(in)) {
      const int64_t now = mono_ns();
      if (!drop_if_backlogged(in, now)) handle(in);
      housekeeping(mono_ns());
      continue;
    }
    const int64_t now = mono_ns();
    housekeeping(now);
    int64_t next = std::min({next_status_ns_, next_model_ns_, next_path_ns_});
    if (!stale_) next = std::min(next, last_receipt() + stale_timeout_ns_ + 1000);
    else if (have_belief_) next = std::min(next, next_stale_belief_ns_);
    input_bell_.wait(seen, std::clamp<int64_t>(next - now, 50000, 10000000));
  }

  RunReport report;
  // What is queued is stepped (the backlog policy still applies), for at most 2 s.
  if (!io_failed_.load()) {
    const int64_t drain_end = mono_ns() + 2000000000LL;
    InputWrench in;
    while (mono_ns() < drain_end && input_.pop(in)) {
      const int64_t now = mono_ns();
      if (!drop_if_backlogged(in, now)) {
        handle(in);
        ++report.drained_at_stop;
      }
    }
  }
  report.dropped_at_stop = input_.size();
  // All steps final, flushed before the threads end.
  if (decoder_) {
    decoder_->finish();
    publish_path(true);
  }
  while (belief_status_out_.full() && !io_failed_.load()) {
    output_bell_.ring();
    timespec ts{0, 200000};
    nanosleep(&ts, nullptr);
  }
  publish_status();
  threads_stop_.store(true, std::memory_order_release);
  output_bell_.ring();
  publisher.join();
  receiver.join();

  report.wrenches_received = received_.load();
  report.wrenches_lost = wrench_seqs_.lost();  // the receive thread has ended
  report.seq_duplicates = wrench_seqs_.duplicates();
  report.seq_restarts = wrench_seqs_.restarts();
  if (!wrench_seqs_.empty()) {
    report.first_seq = wrench_seqs_.first();
    report.last_seq = wrench_seqs_.last();
  }
  report.steps = steps_;
  report.invalid_inputs = invalid_;
  report.out_of_order = out_of_order_;
  report.implausible = implausible_;
  report.decode_errors = decode_errors_.load();
  report.poses_received = poses_received_.load();
  report.poses_used = poses_used_.load();
  report.queue_overflows = input_.overflows();
  report.backlog_dropped = backlog_dropped_;
  report.deadline_misses = deadline_misses_;
  report.messages_published = published_.load();
  report.messages_dropped = belief_status_out_.overflows() + path_model_out_.overflows();
  report.publish_errors = publish_errors_.load();
  report.io_failed = io_failed_.load();
  if (io_failed_.load(std::memory_order_acquire)) report.error = io_error_;
  return report;
}

}  // namespace cfid::process
