file(GLOB PHOTIC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(photic ${PHOTIC_CLI_SOURCES})
target_link_libraries(photic PRIVATE photic::render CLI11::CLI11 photic_warnings)
