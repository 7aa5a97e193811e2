#pragma once
// One function per subcommand (cli/<name>.cpp) registers it with the app; the work runs
// in the subcommand's callback, and errors propagate to main().
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace photic::cli {

void addInfoCommand(CLI::App& app);
void addConvertCommand(CLI::App& app);
void addRenderCommand(CLI::App& app);
void addCompareCommand(CLI::App& app);
void addExtractCommand(CLI::App& app);

// --size WxH as the scene overrides image.width=W and image.height=H (nothing when size is
// empty); InputError on anything else.
void appendSizeOverrides(const std::string& size, std::vector<std::string>& overrides);

// The exit code a subcommand asked for (0 unless set), e.g. `compare` missing a threshold.
int exitCode();
void setExitCode(int code);

}  // namespace photic::cli
