#!/usr/bin/env bash
# The whole test suite under AddressSanitizer and UndefinedBehaviorSanitizer, into build-asan/
# (or $PHOTIC_BUILD_DIR): installs what is missing, builds the tests with
# -fsanitize=address,undefined and runs them all. Any report fails its test: UBSan stops at the
# first one (halt_on_error), ASan does so by itself, and LeakSanitizer's leaks fail the process
# but for those in tests/lsan.supp (libraries' own, each named there). As root, about 50
# minutes on 2 cores from scratch: 40 for the build (CGAL's units under ASan), 10 for the tests.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/install-deps.sh"
build="${PHOTIC_BUILD_DIR:-$root/build-asan}"
# (build.sh's Release is overridden: the last -D of a variable is the one cmake keeps.)
PHOTIC_BUILD_DIR="$build" bash "$root/scripts/build.sh" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DPHOTIC_SANITIZE=address,undefined -DPHOTIC_BUILD_TESTS=ON
cd "$build"
# intercept_tls_get_addr=0: in a process that has loaded OpenImageIO's module, GCC 12's
# sanitizers record a block of dynamic TLS with bounds that are not addresses ("DTLS 18 at
# 0x3405-0x800004507"), and LeakSanitizer's tracer dies on it with signal 11, failing every
# process that wrote an image through the module. Without the interception dynamic TLS is not
# scanned for pointers; static TLS (photic's own thread_locals) still is.
# fast_unwind_on_malloc=0: OpenMPI's libraries have no frame pointers, and the stacks of their
# leaks would stop before naming them.
export ASAN_OPTIONS="intercept_tls_get_addr=0:detect_stack_use_after_return=1:strict_string_checks=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:${UBSAN_OPTIONS:-}"
export LSAN_OPTIONS="suppressions=$root/tests/lsan.supp:fast_unwind_on_malloc=0:${LSAN_OPTIONS:-}"
ctest --output-on-failure -j"$(nproc)" --timeout 900
