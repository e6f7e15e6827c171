format: cfid-plan/1
task: "rect_corner_2d"
model: "460fd884fe515c4765fd82c7b0cf58ae18585ba12d38a6ca7a83c6a97a663db7"
source: "fuzz"
created: 2026-12-18T14:51:01Z
method: "viterbi"
steps:
  - cf: "B.e0/A.e2"
    contacts: ["B.e0/A.e2"]
    t_start: 0.100000
    t_end: 0.900000
    confidence: 0.8
    wrench_mean: [1, -2, 0.01, 0, 0, 0]
    guard:
      cf_index: 0
      dim: 3
      facets: 
        - [0.0249722, -0.0399556, -0.998889]
        - [-0.957826, -0.287348, 8.53484e-16]
        - [0.957826, -0.287348, 3.46945e-16]
        - [-0.0249722, -0.0399556, 0.998889]
      complement: []
  - cf: "B.e3/A.e3"
    contacts: ["B.e3/A.e3"]
    t_start: 1.100000
    t_end: 1.900000
    confidence: 0.8
    wrench_mean: [1, -2, 0.01, 0, 0, 0]
    guard:
      cf_index: 1
      dim: 3
      facets: 
        - [-0.0249722, 0.0399556, 0.998889]
        - [-0.287348, 0.957826, 1.14925e-16]
        - [-0.287348, -0.957826, -1.68268e-16]
        - [-0.0249722, -0.0399556, -0.998889]
      complement: []
  - cf: "B.v0/A.e2"
    contacts: ["B.v0/A.e2"]
    t_start: 2.100000
    t_end: 2.900000
    confidence: 0.8
    wrench_mean: [1, -2, 0.01, 0, 0, 0]
    guard:
      cf_index: 2
      dim: 3
      facets: 
        - [0.630844, -0.7745, 0.0467511]
        - [-0.959769, -0.2805, -0.0127742]
      complement: 
        - [-0.0249722, 0.0399556, 0.998889]
