# Interface targets every photic target links: warnings, and the optional sanitizers.
add_library(photic_warnings INTERFACE)
target_compile_options(photic_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter)

add_library(photic_options INTERFACE)
if(PHOTIC_SANITIZE)
  target_compile_options(photic_options INTERFACE -fsanitize=${PHOTIC_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(photic_options INTERFACE -fsanitize=${PHOTIC_SANITIZE})
endif()

# Clang (14) as GCC builds: sized deallocation on (the photic executable's operator delete
# keeps big blocks for reuse only when told their size, cli/huge_pages.cpp), and no FP
# contraction outside the files that ask for none themselves (GCC's default in ISO C++ mode).
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_compile_options(-fsized-deallocation -ffp-contract=off)
endif()
