# cfid_plan: the plan format (cfid-plan/1): read, write, check against a model, and the
# guards an executor checks measured wrenches against (guard.h). It needs
# nothing of the estimator, so that a robot executor can link it alone.
add_library(cfid_plan ${CFID_PUBLIC_LIBRARY_TYPE} plan_file.cc check.cc guard.cc)
target_link_libraries(cfid_plan PUBLIC cfid_model cfid_common Eigen3::Eigen PRIVATE yaml-cpp)
target_link_libraries(cfid_all INTERFACE cfid_plan)
