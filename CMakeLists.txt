cmake_minimum_required(VERSION 3.20)
project(photic VERSION 0.1.0 LANGUAGES CXX ASM)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PHOTIC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PHOTIC_SANITIZE "Sanitizers to build with, e.g. address,undefined or thread" "")
set(PHOTIC_DATASETS_DIR "${CMAKE_SOURCE_DIR}/../shared/datasets" CACHE PATH
    "Folder of the shared public data sets (tests skip, or fail under CI=true, without it)")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/cmake")
include(PhoticOptions)
include(PhoticDependencies)

add_subdirectory(core)
add_subdirectory(mesh)
add_subdirectory(render)
add_subdirectory(cli)

if(PHOTIC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# A frame renderer without image output, for callgrind (bench/profile_frame.cpp says why).
# cli/huge_pages.cpp: the same allocation of big blocks as the photic executable.
add_executable(photic_profile_frame bench/profile_frame.cpp cli/scene_setup.cpp cli/exit_code.cpp cli/huge_pages.cpp)
target_include_directories(photic_profile_frame PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(photic_profile_frame PRIVATE photic::render photic_psi_table photic_warnings)

# Micro-benchmarks of the inner loops (Google Benchmark; bench/micro.cpp says what they time).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(photic_micro bench/micro.cpp cli/scene_setup.cpp cli/exit_code.cpp cli/huge_pages.cpp)
  target_include_directories(photic_micro PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_definitions(photic_micro PRIVATE PHOTIC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_libraries(photic_micro PRIVATE photic::render photic_psi_table benchmark::benchmark photic_warnings)
endif()
