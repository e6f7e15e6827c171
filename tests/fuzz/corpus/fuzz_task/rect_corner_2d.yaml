# The paper's 2D example (Hertkorn et al., Fig. 1): a rectangular block B put into the corner
# of A. A's floor is edge e2 (y = 0), its wall edge e3 (x = 0). The limits keep B near the
# corner so that neither of A's far convex vertices (v2 at x = 0.3, v4 at y = 0.3) is reached:
# the graph has the paper's 9 CFs.
format: cfid-task/1
name: rect_corner_2d
dim: 2
static:
  name: corner
  polygon: [[-0.1, -0.1], [0.3, -0.1], [0.3, 0.0], [0.0, 0.0], [0.0, 0.3], [-0.1, 0.3]]
moving:
  name: block
  polygon: [[-0.04, -0.025], [0.04, -0.025], [0.04, 0.025], [-0.04, 0.025]]
friction: 0.3
cone_sides: 60
contact_uncertainty: [0.002, 0.002, 0.0]
contact_tolerance: 0.0005
force_threshold: 1.0
pose_limits:
  x: [0.0, 0.2]
  y: [0.0, 0.2]
  theta: [-0.6, 0.6]
goal: "B.e0/A.e2 + B.e3/A.e3"
