# One test binary per test_*.cc file of the contact model.
file(GLOB CFID_MODEL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
foreach(src ${CFID_MODEL_TESTS})
  get_filename_component(name ${src} NAME_WE)
  cfid_test(model_${name} SOURCES ${src} LIBS cfid_model cfid_octomap fcl Qhull::qhull_r)
endforeach()
# All of physics-dev's demonstrated transitions (the bundled ones run in model_test_cf_enumeration).
cfid_shared_test(model_test_cf_enumeration_physics_dev model_test_cf_enumeration "[shared]")
