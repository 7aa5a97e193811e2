// photic: the command line. The only place that catches errors and picks exit codes:
// 0 success, 1 internal error, 2 bad input (file, scene or flag).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "cli/commands.h"
#include "cli/huge_pages.h"
#include "core/error.h"
#include "core/version.h"

int main(int argc, char** argv) {
  photic::tuneMalloc();
  CLI::App app{"photic: illustrative volume rendering of tetrahedral meshes"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("photic ") + PHOTIC_VERSION);
  photic::cli::addInfoCommand(app);
  photic::cli::addConvertCommand(app);
  photic::cli::addRenderCommand(app);
  photic::cli::addSweepCommand(app);
  photic::cli::addCompareCommand(app);
  photic::cli::addBenchCommand(app);
  photic::cli::addBuildCommand(app);
  photic::cli::addExtractCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const photic::InputError& e) {
    std::fprintf(stderr, "photic: error: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "photic: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "photic: internal error: %s\n", e.what());
    return 1;
  }
  return photic::cli::exitCode();
}
