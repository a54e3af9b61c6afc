#include "mmx/experiment/scene_files.hpp"

#include "mmx/experiment/io.hpp"
#include "mmx/experiment/yaml_visitors.hpp"

namespace mmx {

void writeHeatSources(const std::string& path, const std::vector<HeatSourceConfig>& sources) {
  YAML::Emitter out;
  out.SetDoublePrecision(6);
  out << YAML::Comment("People and heat sources of the scene (scene.heat_sources_file)");
  out << YAML::BeginSeq;
  YamlWriter w(out);
  for (HeatSourceConfig s : sources) {
    out << YAML::BeginMap;
    s.visit(w);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  writeFileAtomic(path, std::string(out.c_str()) + "\n");
}

}  // namespace mmx
