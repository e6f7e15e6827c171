# cfid estimator configuration: the filter (estimator/filter/filter_params.h) and the sequence
# decoder (estimator/decode/decoder.h). Read by `cfid identify`, `cfid eval` and
# cfid-estimator. Unknown keys are refused; every value is checked before anything runs.
# The values below marked "(CV)" were chosen by 5-fold cross-validation over the physics
# development demonstrations (docs/results.md, "Identification"), not on single files.
filter:
  engine: auto              # exact: the belief over every (CF, pose sample) state that holds
                            # mass (2D: ~40 us a step, 3D: milliseconds, so in blocks of 8
                            # samples, `decimate`); particle: a particle filter over them;
                            # auto: exact (3D physics-dev-2: 2/24, 0.556 frames against the
                            # particle filter's 1/24, 0.364)
  sample_rate_hz: auto      # the input's rate: auto = from the demonstration's times (cfid
                            # identify, eval), process.nominal_rate_hz (cfid-estimator). The
                            # per-step values below are per 1 ms; at another rate the filter
                            # turns them into that rate's steps and weighs each sample's
                            # evidence by its share of 1 ms (docs/design.md, "Time, not samples")
  decimate: auto            # samples per engine step, on their mean: auto = 1 in 2D, 8 with the
                            # exact engine in 3D (its step takes milliseconds there)
  particles: 10000          # particle engine: particles over hybrid (CF, pose sample) states
  seed: 1                   # particle engine
  # System model (paper eq. 10), per 1 kHz step; the three sum to 1.
  p_stay: 0.995             # stay in the CF
  p_neighbour: 0.004        # move to a neighbour in the CF graph
  p_through_none: 0.001     # lose and regain contact unseen between two samples: any CF
                            # (also what lets the filter recover from a wrong CF)
  through_none_pose: nearest  # ... landing on that CF's pose nearest the old pose: B cannot
                            # move far in 1 ms (nearest | uniform)
  p_relocate: 0             # the part of p_through_none that lands on any CF and pose: the
                            # filter's own loss of track; none, so that it cannot buy a CF a
                            # better fit by teleporting its pose (CV)
  landing_distance: 0.004   # m: a CF change lands on the new CF's nearest pose, taken with
                            # probability exp(-(d / this)^2 / 2): contacts change between
                            # poses that touch (CV)
  motion_gate: auto         # a move (pose step, CF change) only where the last wrench lies in
                            # its motion cone: B slides or lifts off the way its contacts let it
                            # (true | false | auto: with the exact engine, which can follow it)
  motion_witness: rotation  # with the robot's motion (a motion file; off without one): score
                            # B's orientation against each state's (pose_witness.h) | pose: its
                            # position too | off (CV: rotation 0.900 exact vs pose 0.775)
  motion_every: 20          # one pose measurement per 20 in-contact samples (the pose's errors
                            # hold for tens of ms, as the wrench's do)
  motion_position_sigma: 0.0005  # m per axis: arm, grip, contact compliance (motion_witness: pose)
  motion_rotation_sigma: 0.005   # rad per axis (CV: 0.005 over 0.015)
  motion_outlier: 1.0e-6    # floor of one pose measurement's likelihood
  onset_multi_contact: 1.0  # contact onset (from "no contact"): a CF of k principal contacts
                            # weighs this^(k-1); 1: uniform. < 1 (first touch is one contact)
                            # costs the PF its match to the exact filter (docs/design.md, "The filter")
  pose_move: 0.003          # step to a neighbouring pose sample of the same CF (human pace:
                            # about one pose sample per 0.3 s; a hand holds a pose for a few
                            # tenths of a second)
  neighbour_pose: nearest   # a CF change lands on the new CF's pose nearest the old pose
                            # (nearest | uniform)
  # Measurement model: paper (eq. 12: exp(-d), zero outside the friction cone) or
  # noise_aware (distance in sensor-noise units, normalised by the wrench magnitude,
  # soft friction-cone gate, outlier floor).
  measurement: noise_aware
  use_resulting_cone: false # true: each CF's resulting cone instead of its poses' own cones
  force_threshold: -1       # N; below is "no contact"; -1: the task's force_threshold
  max_force: 10000          # N; a wrench with |f| beyond is implausible: skipped like NaN, counted
                            # (CF_STATUS.invalid_inputs; exit summary "N implausible"); > force_threshold
  max_torque: 1000          # N m; likewise for |tau|
  friction_cone_margin: 0.0 # paper: angular slack (rad) of the friction-cone gate
  sigma_force: 0.05         # N, sensor noise per axis
  sigma_torque: 0.002       # N m, sensor noise per axis
  torque_scale: noise       # noise: torque / sigma_torque; length: torque / (sigma_force * L)
  characteristic_length: 0.05  # m, L for torque_scale: length
  relative_error: 0.05      # model error as a fraction of the wrench magnitude
  grip_sigma_position: 0.0  # m, 1 sigma per axis: how well B's frame in the hand is known;
                            # a torque error of dp x f (docs/grip.md)
  grip_sigma_rotation: 0.0  # rad, 1 sigma per axis (an error that grows with the wrench)
  grip_force: 10.0          # N, the typical contact force at which grip_sigma_position counts
  gate_width: 0.1           # soft gate: sine of the angle outside the friction cone at 1 sigma
  outlier_probability: 1.0e-6  # likelihood floor: no state is ever ruled out by one sample
  occam: true               # noise_aware: likelihood as a density over each cone (narrow cones win ties)
  occam_weight: 0.05        # the Occam factor counts once per wrench correlation time tau, not
                            # per sample: sample period / tau = 1 ms / 20 ms (a demonstrator's
                            # push drifts, it is not redrawn every millisecond)
  occam_extent_weight: 0.01 # the same for its solid-angle term: a wrench that stays put in
                            # nested cones (a tilted CF inside a flush one) is one draw for
                            # seconds (CV)
  occam_samples: 2000       # Monte Carlo directions per state for the cones' solid angles
  resampling: systematic    # systematic | stratified
  resample_threshold: 0.9   # resample when ESS / N falls below this: often, because it costs
                            # no CF shares (resampling runs over the states in order) and it
                            # clears particles of no weight, whose states cost likelihoods
                            # (3D: 2x fewer states per step than at 0.5, docs/results.md)
  roughening: 0.0           # after resampling, P(a particle takes one extra pose step)
  memory_budget: 256MiB     # model + tables + workspace; the estimator refuses to start above
                            # it (rect_corner_2d plans 3 MiB, block_corner_3d 98 MiB)
decoder:
  method: viterbi           # paper | viterbi | fixed-lag
  min_step_s: 0.03          # steps shorter than this are merged into their neighbours
  paper_penalty: 8.0        # paper: cost (nats) of a change between clusters
  transition_penalty: 3000  # viterbi / fixed-lag: cost (nats) of each CF change; a
                            # change must be carried by ~0.3 s of contrary belief (at the
                            # belief floor, -log 1e-4 = 9.2 nats per 1 ms sample) (CV)
  goal_end_penalty: 0       # viterbi: cost (nats) of a plan not ending in the task's goal;
                            # cross-validated, it did not help (docs/results.md)
  belief_floor: 1.0e-4      # smallest probability a decoder takes the log of
  lag_s: 1.0                # fixed-lag: a step is final this long after it ends
