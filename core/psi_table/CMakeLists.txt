# The Psi table of the default size (PreIntegrator::kBuiltPsiSize), computed once at build
# time by photic_psi_gen and embedded in the executables that link photic_psi_table (an
# object library: its object goes into each of them). PreIntegrator::psiTableOfSize takes it
# from there instead of computing it, 35 ms of CPU per process (docs/performance.md item 45);
# an executable without it computes the table as before.
add_executable(photic_psi_gen ${CMAKE_CURRENT_SOURCE_DIR}/psi_gen.cpp)
target_link_libraries(photic_psi_gen PRIVATE photic_core photic_warnings)

set(PHOTIC_PSI_BIN ${PROJECT_BINARY_DIR}/generated/psi_table.bin)
add_custom_command(OUTPUT ${PHOTIC_PSI_BIN}
                   COMMAND photic_psi_gen ${PHOTIC_PSI_BIN}
                   DEPENDS photic_psi_gen
                   COMMENT "Computing the Psi table the executables embed")
set(PHOTIC_PSI_ASM ${PROJECT_BINARY_DIR}/generated/psi_table.S)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/psi_table.S.in ${PHOTIC_PSI_ASM} @ONLY)
set_source_files_properties(${PHOTIC_PSI_ASM} PROPERTIES OBJECT_DEPENDS ${PHOTIC_PSI_BIN})
add_library(photic_psi_table OBJECT ${PHOTIC_PSI_ASM})
