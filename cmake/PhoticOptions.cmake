# Interface targets every photic target links: warnings, and the optional sanitizers.
add_library(photic_warnings INTERFACE)
target_compile_options(photic_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter)

add_library(photic_options INTERFACE)
if(PHOTIC_SANITIZE)
  target_compile_options(photic_options INTERFACE -fsanitize=${PHOTIC_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(photic_options INTERFACE -fsanitize=${PHOTIC_SANITIZE})
endif()
