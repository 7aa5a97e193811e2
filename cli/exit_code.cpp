#include "cli/commands.h"

namespace photic::cli {

namespace {
int gExitCode = 0;
}

int exitCode() { return gExitCode; }
void setExitCode(int code) { gExitCode = code; }

}  // namespace photic::cli
