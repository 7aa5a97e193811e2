#!/usr/bin/env bash
# The whole test suite under ThreadSanitizer, with TBB itself built with ThreadSanitizer (Debian's
# libtbb is not instrumented, so TSan would not see its joins and would report every one of them):
# installs what is missing, fetches Debian's oneTBB source (adding a deb-src entry for bookworm
# where none is configured), builds it with -fsanitize=thread, builds photic's tests with it into
# build-tsan/ (or $PHOTIC_BUILD_DIR) and runs them all with tests/tsan.supp. As root, about 15
# minutes on 2 cores. A report fails its test (TSan's exit code 66).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PHOTIC_BUILD_DIR:-$root/build-tsan}"
bash "$root/scripts/install-deps.sh" dpkg-dev  # dpkg-dev: apt-get source unpacks with dpkg-source

tbb="$build/tbb"
if [ ! -f "$tbb/install/lib/cmake/TBB/TBBConfig.cmake" ]; then
  if ! grep -rqs "deb-src" /etc/apt/sources.list /etc/apt/sources.list.d/; then
    echo "test-tsan: adding a deb-src entry for bookworm (/etc/apt/sources.list.d/photic-deb-src.sources)"
    cat > /etc/apt/sources.list.d/photic-deb-src.sources << 'SRC'
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
    apt-get update -qq
  fi
  # The source of the installed libtbb-dev's version, so that headers and library agree.
  version="$(dpkg-query -W -f='${Version}' libtbb-dev)"
  rm -rf "$tbb/src" && mkdir -p "$tbb/src"
  (cd "$tbb/src" && apt-get source -qq "onetbb=$version")
  src="$(find "$tbb/src" -mindepth 1 -maxdepth 1 -type d -name 'onetbb-*' | head -1)"
  cmake -S "$src" -B "$tbb/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTBB_TEST=OFF -DTBB_STRICT=OFF \
    -DTBB_SANITIZE=thread -DCMAKE_INSTALL_PREFIX="$tbb/install"
  cmake --build "$tbb/build" -j"$(nproc)"
  cmake --install "$tbb/build"
fi

# (build.sh's Release is overridden: the last -D of a variable is the one cmake keeps.)
PHOTIC_BUILD_DIR="$build" bash "$root/scripts/build.sh" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPHOTIC_SANITIZE=thread \
  -DTBB_DIR="$tbb/install/lib/cmake/TBB" -DPHOTIC_BUILD_TESTS=ON
cd "$build"
TSAN_OPTIONS="suppressions=$root/tests/tsan.supp ${TSAN_OPTIONS:-}" ctest --output-on-failure -j"$(nproc)" --timeout 900
