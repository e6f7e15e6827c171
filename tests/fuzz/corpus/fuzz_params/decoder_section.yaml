decoder:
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
