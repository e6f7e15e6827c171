format: cfid-task/1
name: mesh_task
dim: 3
static:
  name: plate
  polyhedron:
    vertices: [[-0.1, -0.1, -0.02], [0.1, -0.1, -0.02], [0.1, 0.1, -0.02], [-0.1, 0.1, -0.02],
               [-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
    faces: [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
moving:
  name: box
  mesh: box.obj
friction: 0.3
pose_limits: {x: [-0.05, 0.05], y: [-0.05, 0.05], z: [0, 0.05], roll: [-0.3, 0.3], pitch: [-0.3, 0.3], yaw: [-0.3, 0.3]}
goal: "B.f0/A.f1"
