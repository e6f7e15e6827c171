# cfid_model: task files, geometry, CF graph (FCL), voxmap-pointshell (OctoMap), wrench
# spaces, cone facets, convex hulls and similarity (qhull; qhull_run.h is private to this
# library), NNLS, the Chebyshev-centre LP, the model file. Offline only; produces one immutable
# Model. Sources: every .cc here.
file(GLOB CFID_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(cfid_model ${CFID_PUBLIC_LIBRARY_TYPE} ${CFID_MODEL_SOURCES})
target_link_libraries(cfid_model
  PUBLIC cfid_common Eigen3::Eigen
  PRIVATE fcl cfid_octomap Qhull::qhull_r yaml-cpp)
target_link_libraries(cfid_all INTERFACE cfid_model)
