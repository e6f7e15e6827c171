# Installing and packaging (cmake/install.cmake, cmake/package.cmake): the build tree installed
# into a temporary prefix with a downstream project built against it, and the .deb unpacked
# into a fresh root. Both need the programs built (ALL); 77: what they need is absent, skipped.
# A static build (CFID_SHARED=OFF, the fuzz build) installs nothing: both are skipped there.
if(CFID_PUBLIC_LIBRARY_TYPE STREQUAL "SHARED")
  cfid_script_test(install_test_tree COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh
                   TIMEOUT 300 LABELS install)
  cfid_script_test(install_test_deb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_deb.sh ${PROJECT_VERSION}
                   TIMEOUT 300 LABELS install)
else()
  foreach(name install_test_tree install_test_deb)
    cfid_script_test(${name} COMMAND bash -c "echo 'SKIPPED: ${name} needs CFID_SHARED=ON (a static build installs nothing)' && exit 77"
                     LABELS install)
  endforeach()
endif()
set_tests_properties(install_test_tree install_test_deb PROPERTIES SKIP_RETURN_CODE 77)
