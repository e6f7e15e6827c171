# A box B put into the corner of three faces of A (like the physics-dev box_corner_3d task):
# floor f6 (z = 0), wall f7 (x = 0), wall f8 (y = 0). The limits keep B within reach of the
# corner only: A's far convex edges (at 0.3 m) cannot be touched.
format: cfid-task/1
name: block_corner_3d
dim: 3
static:
  name: corner3
  polyhedron:
    vertices: [[-0.1, -0.1, -0.1], [0.3, -0.1, -0.1], [0.3, 0.3, -0.1], [-0.1, 0.3, -0.1],
               [-0.1, -0.1, 0.3], [0.3, -0.1, 0.3], [-0.1, 0.3, 0.3], [0, 0, 0], [0.3, 0, 0],
               [0, 0.3, 0], [0, 0, 0.3], [0.3, 0.3, 0], [0.3, 0, 0.3], [0, 0.3, 0.3]]
    faces: [[0, 3, 2, 1], [0, 4, 6, 3], [0, 1, 5, 4], [1, 2, 11, 8, 12, 5], [3, 6, 13, 9, 11, 2],
            [4, 5, 12, 10, 13, 6], [7, 8, 11, 9], [7, 9, 13, 10], [7, 10, 12, 8]]
moving:
  name: box
  polyhedron:
    vertices: [[-0.03, -0.035, -0.025], [0.03, -0.035, -0.025], [0.03, 0.035, -0.025], [-0.03, 0.035, -0.025],
               [-0.03, -0.035, 0.025], [0.03, -0.035, 0.025], [0.03, 0.035, 0.025], [-0.03, 0.035, 0.025]]
    faces: [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
friction: 0.3
cone_sides: 60
contact_uncertainty: [0.002, 0.002, 0.002]
contact_tolerance: 0.0005
force_threshold: 1.0
pose_limits:
  x: [0.0, 0.2]
  y: [0.0, 0.2]
  z: [0.0, 0.2]
  roll: [-0.6, 0.6]
  pitch: [-0.6, 0.6]
  yaw: [-0.6, 0.6]
goal: "B.f0/A.f6 + B.f2/A.f8 + B.f5/A.f7"
