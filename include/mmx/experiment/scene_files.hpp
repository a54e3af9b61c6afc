#pragma once
// Heat-source lists as YAML files (scene.heat_sources_file).
#include <string>
#include <vector>

#include "mmx/scene/scene.hpp"

namespace mmx {

/// Writes a YAML list of heat sources (the format scene.heat_sources_file reads).
void writeHeatSources(const std::string& path, const std::vector<HeatSourceConfig>& sources);

}  // namespace mmx
