// The files an output directory's manifest lists (docs/outputs.md), for the CLI suites.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "support/command_fixture.hpp"

namespace quadforce::testing_support {

/// The names DIR/.quadforce-manifest.json lists, in its order.
inline std::vector<std::string> manifest_names(const fs::path& dir) {
  const auto manifest = nlohmann::json::parse(read_file(dir / ".quadforce-manifest.json"));
  std::vector<std::string> names;
  for (const auto& f : manifest.at("files")) names.push_back(f.at("name").get<std::string>());
  return names;
}

}  // namespace quadforce::testing_support
