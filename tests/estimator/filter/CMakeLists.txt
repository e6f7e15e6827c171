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
