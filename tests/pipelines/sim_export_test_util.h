#pragma once

// Tiny scenarios for the export tests: a kinematic vehicle circling 1.5 m above the floor scene
// (textures at a quarter of their density) with a downward 160x120 pinhole camera and every
// other sensor at its default rate.

#include <filesystem>
#include <map>
#include <string>

#include "mavis/sim/scenario.h"

namespace mavis::pipelines::testing {

struct TinyScenarioOptions {
  int num_vehicles = 1;
  double duration_s = 1.0;
  bool grey = true;
  bool colour = false;
  bool depth = false;
  std::string scene = "floor";
};

sim::Scenario MakeTinyScenario(const TinyScenarioOptions& options = {});

// Every regular file under root (relative path -> contents).
std::map<std::string, std::string> ReadTree(const std::filesystem::path& root);

}  // namespace mavis::pipelines::testing
