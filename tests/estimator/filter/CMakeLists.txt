# Filter tests. test_filter_no_alloc interposes malloc/new for the whole binary, so every
# test_*.cc is its own binary.
file(GLOB CFID_FILTER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
foreach(src ${CFID_FILTER_TESTS})
  get_filename_component(name ${src} NAME_WE)
  cfid_test(filter_${name} SOURCES ${src} LIBS cfid_filter cfid_model cfid_simulate cfid_offline TIMEOUT 300)
endforeach()
# One test per bundled task (the same binary; CFID_TEST_TASKS picks the task), each with the
# shipped config/estimator.yaml and two measurement models (eq. 12, noise-aware) at 20,000 particles:
# TV within 3 times the Monte Carlo floor, and below 0.02. The 3D ones build their models into the build's
# cache (build/cache) and set up the fixture the 3D chain test needs, so that it reuses the
# model instead of building it again. In CTest the 3D ones check the noise-aware model alone
# (the exact filter steps every sample there, minutes per model); the long form checks both:
#   CFID_TEST_TASKS=block_corner_3d.yaml CFID_TEST_MEASUREMENT=paper,noise_aware \
#     build/tests/filter_test_bundled_models
set_tests_properties(filter_test_bundled_models PROPERTIES
  ENVIRONMENT "${CFID_TEST_ENV};CFID_TEST_TASKS=rect_corner_2d.yaml")
foreach(task block_corner_3d peg_hole_3d)
  add_test(NAME filter_test_bundled_${task} COMMAND filter_test_bundled_models WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(filter_test_bundled_${task} PROPERTIES TIMEOUT 900 LABELS unit
    ENVIRONMENT "${CFID_TEST_ENV};CFID_TEST_TASKS=${task}.yaml;CFID_TEST_MEASUREMENT=noise_aware"
    FIXTURES_SETUP model_${task})
endforeach()
