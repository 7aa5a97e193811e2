file(GLOB PHOTIC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM PHOTIC_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sweep_mpi.cpp)

# MPI is linked into photic but compiled into this one file: no other file sees mpi.h.
add_library(photic_sweep_mpi STATIC sweep_mpi.cpp)
target_link_libraries(photic_sweep_mpi PRIVATE photic::core photic_warnings)
if(PHOTIC_MPI)
  target_link_libraries(photic_sweep_mpi PRIVATE MPI::MPI_CXX)
  target_compile_definitions(photic_sweep_mpi PRIVATE PHOTIC_WITH_MPI)
endif()

add_executable(photic ${PHOTIC_CLI_SOURCES})
# photic_psi_table: the Psi table of the default size as the build computed it (core/psi_table).
target_link_libraries(photic PRIVATE photic_sweep_mpi photic::render photic_psi_table CLI11::CLI11 photic_warnings)
