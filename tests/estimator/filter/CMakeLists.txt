# Filter tests. test_filter_no_alloc interposes malloc/new for the whole binary, so every
# test_*.cc is its own binary.
file(GLOB CFID_FILTER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
foreach(src ${CFID_FILTER_TESTS})
  get_filename_component(name ${src} NAME_WE)
  cfid_test(filter_${name} SOURCES ${src} LIBS cfid_filter cfid_model TIMEOUT 300)
endforeach()
# The bundled-model check needs the model builder; until it lands the test skips with a note.
if(EXISTS ${CMAKE_SOURCE_DIR}/estimator/model/model_builder.cc)
  target_compile_definitions(filter_test_bundled_models PRIVATE CFID_HAVE_MODEL_BUILDER=1)
endif()
# One test per bundled task (the same binary; CFID_TEST_TASKS picks the task). The 3D ones
# build their models into the build's cache (build/cache) and set up the fixture the 3D chain
# test needs, so that it reuses the model instead of building it again.
# - filter_test_bundled_models: rect_corner_2d, the untempered likelihood (occam_weight 1),
#   20,000 particles, TV < 0.02 (the issue's check).
# - filter_test_bundled_rect_shipped: rect_corner_2d with the shipped occam_weight 0.05, whose
#   flatter posteriors need more particles: 80,000, TV < 0.02 (0.013; 0.03-0.04 at 20,000).
# - peg_hole_3d, shipped params: 20,000 particles, TV < 0.02 (0.009).
# - block_corner_3d, shipped params: 80,000 particles, TV < 0.02 (0.016). Known gap (issue 3):
#   0.045 at 20,000 particles (4501 states).
set(CFID_TEST_ENV "CFID_SOURCE_DIR=${CMAKE_SOURCE_DIR};CFID_BUILD_DIR=${CMAKE_BINARY_DIR};CFID_SHARED_DIR=${CMAKE_SOURCE_DIR}/../shared")
set_tests_properties(filter_test_bundled_models PROPERTIES
  ENVIRONMENT "${CFID_TEST_ENV};CFID_TEST_TASKS=rect_corner_2d.yaml;CFID_TEST_OCCAM_WEIGHT=1")
add_test(NAME filter_test_bundled_rect_shipped COMMAND filter_test_bundled_models WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(filter_test_bundled_rect_shipped PROPERTIES TIMEOUT 300 LABELS unit
  ENVIRONMENT "${CFID_TEST_ENV};CFID_TEST_TASKS=rect_corner_2d.yaml;CFID_TEST_PARTICLES=80000")
foreach(spec "block_corner_3d;80000" "peg_hole_3d;20000")
  list(GET spec 0 task)
  list(GET spec 1 particles)
  add_test(NAME filter_test_bundled_${task} COMMAND filter_test_bundled_models WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(filter_test_bundled_${task} PROPERTIES TIMEOUT 600 LABELS unit
    ENVIRONMENT "${CFID_TEST_ENV};CFID_TEST_TASKS=${task}.yaml;CFID_TEST_PARTICLES=${particles}"
    FIXTURES_SETUP model_${task})
endforeach()
