file(GLOB PHOTIC_MESH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/build/*.cpp)
add_library(photic_mesh STATIC ${PHOTIC_MESH_SOURCES})
add_library(photic::mesh ALIAS photic_mesh)
target_link_libraries(photic_mesh PUBLIC photic::core PRIVATE ZLIB::ZLIB photic_warnings)
