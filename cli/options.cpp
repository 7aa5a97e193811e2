// Option parsing shared by the subcommands.
#include <cstdio>

#include "cli/commands.h"
#include "core/error.h"

namespace photic::cli {

void appendSizeOverrides(const std::string& size, std::vector<std::string>& overrides) {
  if (size.empty()) return;
  int w = 0, h = 0;
  char extra = 0;
  if (std::sscanf(size.c_str(), "%dx%d%c", &w, &h, &extra) != 2 || w < 1 || h < 1)
    throw InputError("--size: expected WxH (e.g. 1024x768), found '" + size + "'");
  overrides.push_back("image.width=" + std::to_string(w));
  overrides.push_back("image.height=" + std::to_string(h));
}

}  // namespace photic::cli
