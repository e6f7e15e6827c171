# A block B pushed over a step: A's lower floor (e5, y = 0) meets a riser (e4, x = 0.15)
# up to the upper floor (e3, y = 0.02). The step's top corner v4 = (0.15, 0.02) is a
# convex vertex of A, so B's faces can touch it (B.e0/A.v4, B.e3/A.v4): contacts the
# corner task does not have. Goal: B lying flat on the upper floor.
format: cfid-task/1
name: step_2d
dim: 2
static:
  name: step
  polygon: [[-0.1, 0.0], [-0.1, -0.1], [0.4, -0.1], [0.4, 0.02], [0.15, 0.02], [0.15, 0.0]]
moving:
  name: block
  polygon: [[-0.04, -0.015], [0.04, -0.015], [0.04, 0.015], [-0.04, 0.015]]
friction: 0.3
cone_sides: 60
contact_uncertainty: [0.002, 0.002, 0.0]
contact_tolerance: 0.0005
force_threshold: 1.0
pose_limits:
  x: [0.05, 0.3]
  y: [0.0, 0.08]
  theta: [-0.6, 0.6]
goal: "B.e0/A.e3"
