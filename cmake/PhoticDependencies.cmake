# Third-party dependencies, all from Debian 12 packages (see README "Quick start").
find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(embree 3 REQUIRED)
find_package(PkgConfig REQUIRED)
# OpenImageIO's CMake config drags OpenCV's include dirs in; pkg-config does not. It is linked
# only into the image module (render/image_backend.h); PNGs are written with libpng itself.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(PNG REQUIRED)

find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(TETGEN_LIBRARY tet REQUIRED)
add_library(photic_tetgen INTERFACE)
target_include_directories(photic_tetgen SYSTEM INTERFACE ${TETGEN_INCLUDE_DIR})
target_compile_definitions(photic_tetgen INTERFACE TETLIBRARY)
target_link_libraries(photic_tetgen INTERFACE ${TETGEN_LIBRARY})

# Header-only CGAL 5.5 (it brings Boost, GMP and MPFR); linked only by the builder objects.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL REQUIRED)

# MPI, optional: `mpirun -np N photic sweep ...` shares the frames across ranks. Only
# cli/sweep_mpi.cpp sees mpi.h (cli/CMakeLists.txt). The C++ bindings are not used.
option(PHOTIC_WITH_MPI "Build photic sweep with MPI when MPI is found" ON)
set(PHOTIC_MPI OFF)
if(PHOTIC_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(PHOTIC_MPI ON)
  else()
    message(STATUS "MPI not found (Debian: libopenmpi-dev): photic sweep runs in one process")
  endif()
endif()
