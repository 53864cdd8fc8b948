// Custom Catch2 (v2) main: prints library / dependency versions and the random seed, then runs the tests.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <iostream>

#include "nexting/config.hpp"

int main(int argc, char* argv[]) {
  Catch::Session session;

  const int rc = session.applyCommandLine(argc, argv);
  if (rc != 0) {
    return rc;  // command line error
  }

  const Catch::ConfigData& cfg = session.configData();
  // Keep stdout clean for listing modes: catch_discover_tests parses --list-test-names-only output.
  const bool listing = cfg.showHelp || cfg.listTests || cfg.listTestNamesOnly || cfg.listTags ||
                       cfg.listReporters;
  if (!listing) {
    std::cout << "nexting " << NEXTING_VERSION_MAJOR << '.' << NEXTING_VERSION_MINOR << '.'
              << NEXTING_VERSION_PATCH << " | Eigen " << EIGEN_WORLD_VERSION << '.' << EIGEN_MAJOR_VERSION
              << '.' << EIGEN_MINOR_VERSION << " | Catch2 " << CATCH_VERSION_MAJOR << '.'
              << CATCH_VERSION_MINOR << '.' << CATCH_VERSION_PATCH << " | rng seed " << cfg.rngSeed
              << " (reproduce with --rng-seed " << cfg.rngSeed << ")\n"
              << std::flush;
  }

  return session.run();
}
