file(GLOB PHOTIC_MESH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/build/*.cpp)
# CGAL and TetGen stay in these translation units (DESIGN.md): their headers, flags and
# warnings reach nothing else.
set(PHOTIC_CGAL_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/build/cgal_surface.cpp ${CMAKE_CURRENT_SOURCE_DIR}/build/cgal_implicit.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/build/cgal_points.cpp ${CMAKE_CURRENT_SOURCE_DIR}/build/cgal_surface_processing.cpp)
set(PHOTIC_TETGEN_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/build/tetgen_builder.cpp)
list(REMOVE_ITEM PHOTIC_MESH_SOURCES ${PHOTIC_CGAL_SOURCES} ${PHOTIC_TETGEN_SOURCES})

# A static library of their own: its PRIVATE dependencies reach photic_mesh's link line only,
# never its compile flags (CGAL's -frounding-math, TETLIBRARY).
add_library(photic_mesh_builders STATIC ${PHOTIC_CGAL_SOURCES} ${PHOTIC_TETGEN_SOURCES})
target_link_libraries(photic_mesh_builders PRIVATE photic::core CGAL::CGAL photic_tetgen photic_warnings)
# CGAL's own headers warn under -Wextra (unused typedefs, deprecated copies); ours stay clean.
target_compile_options(photic_mesh_builders PRIVATE -Wno-unused-local-typedefs -Wno-deprecated-copy)

add_library(photic_mesh STATIC ${PHOTIC_MESH_SOURCES})
add_library(photic::mesh ALIAS photic_mesh)
target_link_libraries(photic_mesh PUBLIC photic::core PRIVATE ZLIB::ZLIB photic_mesh_builders photic_warnings)
