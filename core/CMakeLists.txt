file(GLOB PHOTIC_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(photic_core STATIC ${PHOTIC_CORE_SOURCES})
add_library(photic::core ALIAS photic_core)
target_include_directories(photic_core PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(photic_core PUBLIC glm::glm TBB::tbb nlohmann_json::nlohmann_json photic_options
                      PRIVATE photic_warnings)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.h.in ${PROJECT_BINARY_DIR}/generated/core/version.h @ONLY)
add_subdirectory(psi_table)
