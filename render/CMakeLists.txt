file(GLOB PHOTIC_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(PHOTIC_RENDER_SOURCES)
  add_library(photic_render STATIC ${PHOTIC_RENDER_SOURCES})
  target_link_libraries(photic_render PUBLIC photic::mesh PRIVATE embree PkgConfig::OIIO photic_warnings)
else()
  # Until the ray caster lands the render library has no sources of its own.
  add_library(photic_render INTERFACE)
  target_link_libraries(photic_render INTERFACE photic::mesh)
endif()
add_library(photic::render ALIAS photic_render)
# The walk's edge tests must give bit-identical results in the two tets of a face.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/renderer.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
