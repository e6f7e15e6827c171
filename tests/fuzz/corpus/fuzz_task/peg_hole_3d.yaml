# A square peg B (20 x 20 x 40 mm) into a square hole of A (22 x 22 mm, 20 mm deep): 1 mm
# clearance on each side. A's top face around the hole is given as four quads (a face is one
# loop, so a face with a hole is split); the seams between them are flat edges and are never
# named. Faces: f0..f3 top quads (front, right, back, left), f4..f7 hole walls (front y-,
# right x+, back y+, left x-), f8 hole bottom, f9..f13 outer sides and bottom.
# The limits keep the peg at the hole's entrance: its centre within 1.5 mm of the hole's axis,
# its bottom from 3 mm above the entrance to 8 mm into the hole (the bottom is not reached),
# tilted by at most 0.05 rad. Goal: inserted, pressed into the hole's front-left corner.
format: cfid-task/1
name: peg_hole_3d
dim: 3
static:
  name: holed_block
  polyhedron:
    vertices: [[-0.05, -0.05, 0], [0.05, -0.05, 0], [0.05, 0.05, 0], [-0.05, 0.05, 0],
               [-0.011, -0.011, 0], [0.011, -0.011, 0], [0.011, 0.011, 0], [-0.011, 0.011, 0],
               [-0.011, -0.011, -0.02], [0.011, -0.011, -0.02], [0.011, 0.011, -0.02], [-0.011, 0.011, -0.02],
               [-0.05, -0.05, -0.04], [0.05, -0.05, -0.04], [0.05, 0.05, -0.04], [-0.05, 0.05, -0.04]]
    faces: [[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7],
            [4, 5, 9, 8], [5, 6, 10, 9], [6, 7, 11, 10], [7, 4, 8, 11],
            [8, 9, 10, 11],
            [0, 12, 13, 1], [1, 13, 14, 2], [2, 14, 15, 3], [3, 15, 12, 0], [12, 15, 14, 13]]
moving:
  name: peg
  polyhedron:
    vertices: [[-0.01, -0.01, -0.02], [0.01, -0.01, -0.02], [0.01, 0.01, -0.02], [-0.01, 0.01, -0.02],
               [-0.01, -0.01, 0.02], [0.01, -0.01, 0.02], [0.01, 0.01, 0.02], [-0.01, 0.01, 0.02]]
    faces: [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
friction: 0.2
cone_sides: 60
contact_uncertainty: [0.001, 0.001, 0.001]
contact_tolerance: 0.0002
force_threshold: 1.0
pose_limits:
  x: [-0.0015, 0.0015]
  y: [-0.0015, 0.0015]
  z: [0.012, 0.023]
  roll: [-0.05, 0.05]
  pitch: [-0.05, 0.05]
  yaw: [-0.02, 0.02]
goal: "B.f2/A.f4 + B.f5/A.f7"
