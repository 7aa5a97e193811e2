file(GLOB PHOTIC_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(photic_render STATIC ${PHOTIC_RENDER_SOURCES})
target_link_libraries(photic_render PUBLIC photic::mesh ${CMAKE_DL_LIBS} PRIVATE embree PNG::PNG ZLIB::ZLIB photic_warnings)
add_library(photic::render ALIAS photic_render)
# The walk's edge tests must give bit-identical results in the two tets of a face; the line
# test's vector lanes (pel.cpp) the scalar test's values, and so the entry raster's
# (entry_scene.cpp) its scalar rows'.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/renderer.cpp ${CMAKE_CURRENT_SOURCE_DIR}/pel.cpp
                            ${CMAKE_CURRENT_SOURCE_DIR}/entry_scene.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")

# OpenImageIO in a module opened on first use (image_backend.h says why): the programs that
# link photic_render do not load its ~260 libraries unless they write or read an image.
add_library(photic_oiio MODULE oiio/oiio_backend.cpp)
target_include_directories(photic_oiio PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(photic_oiio PRIVATE PkgConfig::OIIO photic_warnings)
set_target_properties(photic_oiio PROPERTIES CXX_VISIBILITY_PRESET hidden)
add_dependencies(photic_render photic_oiio)
target_compile_definitions(photic_render PRIVATE PHOTIC_IMAGE_MODULE_PATH="$<TARGET_FILE:photic_oiio>")
