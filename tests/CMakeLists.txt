find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB_RECURSE PHOTIC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(photic_tests ${PHOTIC_TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/test_support.cpp)
target_link_libraries(photic_tests PRIVATE photic::render photic_psi_table GTest::gtest_main photic_warnings)
target_include_directories(photic_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(photic_tests PRIVATE
  PHOTIC_DATASETS_DIR="${PHOTIC_DATASETS_DIR}"
  PHOTIC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  PHOTIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PHOTIC_BINARY="$<TARGET_FILE:photic>"
  PHOTIC_IMAGE_MODULE_FOR_TESTS="$<TARGET_FILE:photic_oiio>")
add_dependencies(photic_tests photic)
gtest_discover_tests(photic_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
# cli/huge_pages.cpp replaces operator new and delete for the photic executable: its test
# binary has it alone (not the libraries, not the other tests).
add_executable(photic_huge_pages_tests ${CMAKE_CURRENT_SOURCE_DIR}/cli/huge_pages_check.cpp
                                       ${PROJECT_SOURCE_DIR}/cli/huge_pages.cpp)
target_link_libraries(photic_huge_pages_tests PRIVATE GTest::gtest_main photic_warnings)
target_include_directories(photic_huge_pages_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(photic_huge_pages_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
# The MPI sweep tests (SweepMpi.* in tests/cli/sweep_cli_test.cpp) need photic built with MPI,
# and mpirun; they are compiled only then.
if(PHOTIC_MPI AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(photic_tests PRIVATE PHOTIC_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
