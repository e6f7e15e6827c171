// The cfid-estimator process core: LCM in, ring buffer, filter thread, LCM out.
//
//   LCM thread ──FT_WRENCH decode──▶ SpscRing<InputWrench> ──▶ filter thread (run())
//        ▲                                                        │ filter step, decoder,
//        │ lcm.handle()                                           │ encode into preallocated
//        │                                                        ▼ slots
//   publisher thread ◀── MessageRing (CF_BELIEF, CF_STATUS) / MessageRing (CF_PATH, CF_MODEL)
//
// - The filter thread never blocks on I/O and never allocates after start: it pops wrenches,
//   steps the filter, and encodes messages into fixed slots that the publisher thread sends.
//   When idle it sleeps on a futex doorbell (with a timeout for its timers).
// - CF_BELIEF per wrench (with the wrench's utime and seq); CF_PATH when the decoder's path
//   changes (a step added, its CF changed, a step final: at once; an open step that only grew
//   longer: with the next CF_STATUS) and at path_refresh_hz whatever happens (a lost CF_PATH
//   is recovered by the next; its run_id names this run, first_step its window's place);
//   CF_MODEL at start and at model_rate_hz; CF_STATUS at status_rate_hz.
// - Stale input (no wrench received for stale_timeout_s, whatever the ring holds: a backlog is
//   not stale input): CF_STATUS says so and the last belief is republished with `stale` set
//   at status_rate_hz; the next wrench resumes. Gaps in the input, for the decoder, are
//   judged by the wrenches' own utimes.
// - The input stopped out of contact for the decoder's lag (decoder.lag_s): the decoder gets
//   its lag's worth of no-contact samples after the last wrench, so the steps are final (and
//   CF_PATH says so) without waiting for SIGTERM; the next wrench continues after them.
// - Backlog: a wrench that waited in the ring longer than max_backlog_ms is dropped unstepped
//   (CF_STATUS.backlog_dropped, last_error, the run's report); the decoder is not told of a
//   gap for it.
// - Wrenches whose utime does not increase, or whose seq does not increase without a pause of
//   stale_timeout_s before it (a restarted driver), wrenches with NaN or infinite values or
//   beyond max_force / max_torque (and, with skip_flagged, SATURATED / SENSOR_ERROR /
//   INCOMPLETE / STALE ones: the last two are held values, not measurements) are counted as invalid inputs and skipped; messages that fail
//   lcmtypes/wire_check.h are counted as decode errors. Both are reported in
//   CF_STATUS.last_error, and the run's report breaks the invalid ones down.
// - Loss: the LCM thread counts the FT_WRENCH seqs that never arrived (SeqGapCounter: gaps,
//   less late arrivals; a count that starts again is a new stream), in
//   CF_STATUS.wrenches_lost and the run's report. It drains the socket on its own thread and
//   LCM queues up to lcm_queue_capacity wrenches for it, so the process itself drops none
//   before the ring (whose overflows are counted apart).
// - Stop (SIGINT / SIGTERM via the stop flag): the current step finishes, what is queued is
//   stepped for up to 2 s (the backlog policy still applies; the rest is counted in
//   dropped_at_stop), the decoder finishes (all steps final), CF_PATH and CF_STATUS are
//   flushed, the threads end.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <cfid/cf_belief_t.hpp>
#include <cfid/cf_model_t.hpp>
#include <cfid/cf_path_t.hpp>
#include <cfid/cf_status_t.hpp>

#include "estimator/decode/fixed_lag.h"
#include "estimator/filter/filter.h"
#include "estimator/model/model.h"
#include "common/motion.h"
#include "estimator/process/doorbell.h"
#include "estimator/process/process_params.h"
#include "estimator/process/seq_gap_counter.h"
#include "estimator/process/spsc_ring.h"
#include "estimator/process/step_time_stats.h"

namespace cfid::process {

struct InputWrench {
  int64_t utime = 0;
  int64_t seq = 0;
  Wrench w = Wrench::Zero();
  int32_t status = 0;
  int64_t received_ns = 0;  // monotonic clock at decode
  int64_t recv_utime = 0;   // LCM's receipt time (wall clock, us)
  bool has_pose = false;    // OBJECT_POSE of this sample (same seq) arrived before it
  MotionSample pose;        // B's pose in the base frame (t unused)
};

// Everything sized at start, in bytes; the total must fit memory_budget.
struct MemoryPlan {
  size_t model = 0;           // the const Model (estimate from its containers)
  size_t filter = 0;          // filter tables + workspace (filter::MemoryReport::total)
  size_t input_ring = 0;
  size_t output_rings = 0;
  size_t decoder = 0;
  size_t messages = 0;        // the message objects reused every step
  size_t total = 0;
  size_t budget = 0;
  std::string describe() const;  // one line with every part, in MiB
};

// Bytes held by a Model's containers (matrices, vectors, strings), an estimate from sizes.
size_t model_bytes(const model::Model& model);

// Computes the plan without allocating the filter; throws cfid::BudgetError when the total
// exceeds the budget ("memory budget: need 80.2 MiB ..., budget 64.0 MiB: over by 16.2 MiB").
MemoryPlan plan_memory(const model::Model& model, const filter::FilterParams& filter_params,
                       const ProcessParams& params, size_t decoder_bytes);
void check_budget(const MemoryPlan& plan);

struct RunReport {
  uint64_t wrenches_received = 0;
  uint64_t wrenches_lost = 0;     // FT_WRENCH seqs that never arrived (CF_STATUS.wrenches_lost)
  uint64_t seq_duplicates = 0;    // FT_WRENCH seqs received twice
  uint64_t seq_restarts = 0;      // the driver's count started again (a new stream)
  int64_t first_seq = 0;          // the last stream's first and newest seq (0 0: none received)
  int64_t last_seq = 0;
  uint64_t steps = 0;
  uint64_t invalid_inputs = 0;    // every wrench skipped (CF_STATUS.invalid_inputs), of which
  uint64_t out_of_order = 0;      //   utime or seq did not increase
  uint64_t implausible = 0;       //   |f| > max_force or |tau| > max_torque
  uint64_t decode_errors = 0;
  uint64_t poses_received = 0;    // OBJECT_POSE messages decoded
  uint64_t poses_used = 0;        // wrenches that went to the filter with their pose
  uint64_t queue_overflows = 0;
  uint64_t deadline_misses = 0;   // steps longer than a sample's period (a block's, decimate)
  uint64_t messages_published = 0;
  uint64_t messages_dropped = 0;  // output rings full (publisher behind)
  uint64_t publish_errors = 0;
  uint64_t backlog_dropped = 0;   // dropped unstepped: queued longer than max_backlog_ms
  uint64_t drained_at_stop = 0;   // queued when the stop came, stepped before the end
  uint64_t dropped_at_stop = 0;   // queued when the stop came, not stepped (the drain's 2 s ran out)
  bool io_failed = false;         // an LCM or realtime failure ended the run
  std::string error;
};

class Estimator {
 public:
  // `lcm` must outlive the Estimator; it is used by the receive and publish threads only.
  // `decoder`, the online fixed-lag smoother whose steps CF_PATH carries, may be null (no
  // CF_PATH). Throws InputError (params do not fit the model),
  // BudgetError (over memory_budget) or IoError (LCM subscription).
  Estimator(const model::Model& model, const filter::FilterParams& filter_params,
            const ProcessParams& params, lcm::LCM& lcm,
            std::unique_ptr<decode::FixedLagDecoder> decoder);
  ~Estimator();
  Estimator(const Estimator&) = delete;
  Estimator& operator=(const Estimator&) = delete;

  const MemoryPlan& memory() const { return plan_; }

  // Runs the filter loop on the calling thread (and the LCM threads) until `stop` becomes
  // true or an I/O thread fails. `realtime` applies common/realtime.h to each thread.
  RunReport run(const std::atomic<bool>& stop, bool realtime);

 private:
  enum Channel { kBelief = 0, kStatus, kPath, kModel, kChannels };

  // An I/O thread's end: records the first failure's words, sets io_failed_, wakes the filter.
  void fail_io(const std::string& what);
  void receive_loop(bool realtime);
  void publish_loop(bool realtime);
  void on_wrench(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  // The latest OBJECT_POSE, for the wrench of the same seq (the LCM thread's own).
  void on_object_pose(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  void handle(const InputWrench& in);
  void housekeeping(int64_t now_ns);
  void publish_belief(bool stale);
  void publish_status();
  void publish_model();
  void publish_path(bool wait_for_room);
  template <typename Msg>
  bool enqueue(MessageRing& ring, int channel, const Msg& msg, bool wait_for_room = false);
  void set_error(const char* text);

  const model::Model& model_;
  ProcessParams params_;
  filter::FilterParams filter_params_;
  lcm::LCM& lcm_;
  lcm::Subscription* subscription_ = nullptr;
  lcm::Subscription* pose_subscription_ = nullptr;
  int64_t pose_seq_ = -1;  // seq of pose_; -1: none usable
  MotionSample pose_;
  std::atomic<uint64_t> poses_received_{0}, poses_used_{0};
  std::unique_ptr<decode::FixedLagDecoder> decoder_;
  MemoryPlan plan_;
  std::unique_ptr<filter::Filter> filter_;
  std::string channel_names_[kChannels];

  SpscRing<InputWrench> input_;
  Doorbell input_bell_;
  MessageRing belief_status_out_;  // CF_BELIEF, CF_STATUS: every step, small slots
  MessageRing path_model_out_;     // CF_PATH, CF_MODEL: rare, large slots
  Doorbell output_bell_;

  // Reused message objects (their containers sized once).
  cfid::cf_belief_t belief_msg_;
  cfid::cf_status_t status_msg_;
  cfid::cf_model_t model_msg_;
  cfid::cf_path_t path_msg_;

  // Counters written by the LCM thread.
  SeqGapCounter wrench_seqs_;              // the LCM thread's own until it is joined
  std::atomic<uint64_t> wrenches_lost_{0};  // wrench_seqs_.lost(), for CF_STATUS
  std::atomic<uint64_t> decode_errors_{0};
  std::atomic<uint64_t> received_{0};
  std::atomic<uint64_t> published_{0};
  std::atomic<uint64_t> publish_errors_{0};
  std::atomic<bool> threads_stop_{false};
  std::atomic<int64_t> last_receipt_ns_{0};  // monotonic, of the newest wrench decoded
  std::atomic<bool> io_failed_{false};
  std::atomic<bool> io_error_claimed_{false};  // by the first thread that fails (fail_io)
  std::string io_error_;  // written once, by that thread, before io_failed_ is set

  // Filter-thread state.
  bool have_belief_ = false;
  bool stale_ = false;
  int64_t start_ns_ = 0;
  int64_t last_input_ns_ = 0;
  int64_t next_status_ns_ = 0, next_model_ns_ = 0, next_stale_belief_ns_ = 0, next_path_ns_ = 0;
  int64_t status_period_ns_ = 0, model_period_ns_ = 0, stale_timeout_ns_ = 0, path_period_ns_ = 0;
  double deadline_us_ = 0;
  InputWrench last_input_;
  bool have_input_ = false;
  Eigen::VectorXd no_belief_;  // all zero, n_cf: the belief of the no-contact sample at a gap
  uint64_t steps_ = 0, invalid_ = 0, deadline_misses_ = 0, out_of_order_ = 0, implausible_ = 0;
  uint64_t backlog_dropped_ = 0;
  // The stopped input's flush (housekeeping): done since the last wrench; the decoder's clock
  // after it; how long the input must have stopped, out of contact (the decoder's lag).
  bool flushed_ = false;
  double decoder_until_s_ = -1e300;
  int64_t flush_after_ns_ = INT64_MAX;
  bool dropped_since_input_ = false;  // backlog drops since the last wrench stepped
  int64_t max_backlog_ns_ = 0;
  // The newest receipt of a wrench (or the start): input is stale when it is older than the
  // stale timeout, however far behind the filter thread is.
  int64_t last_receipt() const;
  // Drops `in` (and returns true) when it waited longer than max_backlog_ms.
  bool drop_if_backlogged(const InputWrench& in, int64_t now);
  bool have_order_ = false;  // the utime and seq of the last wrench taken in time order
  int64_t order_utime_ = 0, order_seq_ = 0;
  uint64_t received_at_last_status_ = 0;
  int64_t last_status_ns_ = 0;
  uint64_t last_decode_errors_seen_ = 0;
  // What the last CF_PATH carried (to publish on structural changes only).
  int path_sent_steps_ = 0, path_sent_cf_ = -1;
  bool path_sent_final_ = false, path_dirty_ = false;
  StepTimeStats step_times_;  // this status period's whole-step times (us)
  char error_text_[256] = {0};
};

}  // namespace cfid::process
