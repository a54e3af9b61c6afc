#include "mmx/experiment/config.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "mmx/experiment/yaml_visitors.hpp"

#ifndef MMX_DATA_DIR
#define MMX_DATA_DIR "."
#endif

namespace mmx {

namespace fs = std::filesystem;

namespace {

std::string joinLines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += (s.empty() ? "" : "\n") + l;
  return s;
}

std::vector<std::string> splitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  return parts;
}

bool isIndex(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

// Puts `value` at the dotted path in the tree, creating mappings on the way; a numeric part
// indexes into an existing list (`scene.heat_sources.0.temperature`).
bool applyOverride(YAML::Node root, const Override& o, const YAML::Node& value,
                   std::vector<std::string>& problems) {
  const std::vector<std::string> parts = splitKey(o.key);
  YAML::Node cur;
  cur.reset(root);
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::string& p = parts[i];
    if (cur.IsSequence() && isIndex(p)) {
      const std::size_t k = std::stoul(p);
      if (k >= cur.size()) {
        problems.push_back(o.text + ": index " + p + " is past the end of the list (size " +
                           std::to_string(cur.size()) + ")");
        return false;
      }
      YAML::Node next = cur[k];
      cur.reset(next);
      continue;
    }
    if (!cur[p] || !(cur[p].IsMap() || cur[p].IsSequence()))
      cur[p] = YAML::Node(YAML::NodeType::Map);
    YAML::Node next = cur[p];
    cur.reset(next);
  }
  const std::string& last = parts.back();
  if (cur.IsSequence() && isIndex(last)) {
    const std::size_t k = std::stoul(last);
    if (k >= cur.size()) {
      problems.push_back(o.text + ": index " + last + " is past the end of the list");
      return false;
    }
    cur[k] = value;
  } else {
    cur[last] = value;
  }
  return true;
}

std::string resolvePath(const std::string& path, const fs::path& base) {
  if (path.empty()) return path;
  fs::path p(path);
  if (p.is_relative()) p = base / p;
  return p.lexically_normal().string();
}

YAML::Node loadYamlFile(const std::string& file, std::vector<std::string>& problems) {
  std::ifstream in(file);
  if (!in.good()) {
    std::error_code ec;
    if (!fs::exists(file, ec)) throw ConfigFileError(file + ": no such file");
    throw ConfigFileError(file + ": cannot be opened for reading");
  }
  try {
    return YAML::Load(in);
  } catch (const YAML::ParserException& e) {
    problems.push_back(file + ":" + std::to_string(e.mark.line + 1) + ":" +
                       std::to_string(e.mark.column + 1) + ": not valid YAML: " + e.msg);
    return YAML::Node();
  }
}

// A heat-source file is a YAML list of the same entries as scene.heat_sources.
struct HeatSourceList {
  std::vector<HeatSourceConfig> heat_sources;
  template <class V>
  void visit(V& v) {
    v.list("heat_sources", heat_sources, "");
  }
};

// Deep merge: keys of `over` replace those of `base`, mappings merge key by key.
YAML::Node merged(const YAML::Node& base, const YAML::Node& over) {
  if (!base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : over) {
    const std::string key = kv.first.as<std::string>("");
    out[key] = out[key] ? merged(out[key], kv.second) : YAML::Clone(kv.second);
  }
  return out;
}

// Reads a config file and the files it includes (`include: other.yaml`, relative to it);
// the including file's keys win. Paths in an included file are resolved against the
// including file's folder, so keep path keys in the top file.
YAML::Node loadWithIncludes(const std::string& file, std::vector<std::string>& problems,
                            int depth = 0) {
  YAML::Node root = loadYamlFile(file, problems);
  if (!problems.empty() || !root.IsMap() || !root["include"]) return root;
  const YAML::Node inc = root["include"];
  if (!inc.IsScalar()) {
    problems.push_back(file + ":" + std::to_string(inc.Mark().line + 1) +
                       ": key 'include': expected the path of another config file");
    return root;
  }
  if (depth > 8) {
    problems.push_back(file + ": key 'include': more than 8 nested includes (a cycle?)");
    return root;
  }
  const std::string path = resolvePath(inc.Scalar(), fs::path(file).parent_path());
  YAML::Node base = loadWithIncludes(path, problems, depth + 1);
  root.remove("include");
  return base.IsMap() ? merged(base, root) : root;
}

}  // namespace

ConfigError::ConfigError(std::vector<std::string> problems)
    : std::runtime_error(joinLines(problems)), problems_(std::move(problems)) {}

Override parseOverride(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError({"--set " + text +
                       ": expected KEY=VALUE with KEY a dotted path, e.g. "
                       "map.resolution=0.05"});
  }
  return Override{text.substr(0, eq), text.substr(eq + 1), "--set " + text};
}

ExperimentConfig loadConfig(const std::string& file, const std::vector<Override>& overrides) {
  ReadContext ctx;
  ctx.file = file;
  YAML::Node root(YAML::NodeType::Map);
  if (!file.empty()) {
    root = loadWithIncludes(file, ctx.problems);
    if (!ctx.problems.empty()) throw ConfigError(ctx.problems);
    if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  }
  // Remember which keys the file set, so that paths can be resolved against the right folder.
  const bool mesh_in_file =
      root.IsMap() && root["scene"] && root["scene"].IsMap() && root["scene"]["mesh"];
  const bool sources_in_file =
      root.IsMap() && root["scene"] && root["scene"].IsMap() && root["scene"]["heat_sources_file"];
  bool mesh_overridden = false, sources_overridden = false;
  for (const Override& o : overrides) {
    YAML::Node value;
    try {
      value = YAML::Load(o.value);
    } catch (const YAML::ParserException& e) {
      ctx.problems.push_back(o.text + ": the value is not valid YAML (" + e.msg + ")");
      continue;
    }
    if (value.IsNull() && o.value.empty()) value = YAML::Node(std::string());
    if (!root.IsMap()) break;
    if (applyOverride(root, o, value, ctx.problems)) ctx.override_of[o.key] = o.text;
    mesh_overridden |= o.key == "scene.mesh";
    sources_overridden |= o.key == "scene.heat_sources_file";
  }

  ExperimentConfig config;
  YamlReader reader(root, "", ctx);
  config.visit(reader);
  reader.finish();

  // Relative paths: against the config's folder if they came from the file, against the
  // working directory if from --set, against the bundled data folder for the defaults.
  const fs::path file_dir = file.empty() ? fs::path(".") : fs::absolute(file).parent_path();
  const fs::path data_dir = dataDir();
  const fs::path cwd = ".";
  config.scene.mesh =
      resolvePath(config.scene.mesh, mesh_overridden ? cwd : (mesh_in_file ? file_dir : data_dir));
  config.scene.heat_sources_file =
      resolvePath(config.scene.heat_sources_file,
                  sources_overridden ? cwd : (sources_in_file ? file_dir : data_dir));

  if (!config.scene.heat_sources_file.empty() && ctx.problems.empty()) {
    const std::string& hs = config.scene.heat_sources_file;
    ReadContext hctx;
    hctx.file = hs;
    YAML::Node list = loadYamlFile(hs, hctx.problems);
    if (hctx.problems.empty()) {
      YAML::Node wrapper(YAML::NodeType::Map);
      wrapper["heat_sources"] = list;
      HeatSourceList holder;
      YamlReader r(wrapper, "", hctx);
      holder.visit(r);
      r.finish();
      config.scene.heat_sources.insert(config.scene.heat_sources.end(), holder.heat_sources.begin(),
                                       holder.heat_sources.end());
      // The resolved config is self-contained: the file's sources are now in the list.
      config.scene.heat_sources_file.clear();
    }
    ctx.problems.insert(ctx.problems.end(), hctx.problems.begin(), hctx.problems.end());
  }

  if (!ctx.problems.empty()) throw ConfigError(ctx.problems);
  return config;
}

std::string configToYaml(const ExperimentConfig& config) {
  ExperimentConfig copy = config;
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::BeginMap;
  YamlWriter w(out);
  copy.visit(w);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string configToJson(const ExperimentConfig& config) {
  ExperimentConfig copy = config;
  nlohmann::json j = nlohmann::json::object();
  JsonWriter w(j);
  copy.visit(w);
  return j.dump(2);
}

std::string configReference() {
  ExperimentConfig defaults;
  std::ostringstream s;
  s << "| key | default | meaning |\n| --- | --- | --- |\n";
  DocWriter w(s, "");
  defaults.visit(w);
  return s.str();
}

std::string dataDir() { return MMX_DATA_DIR; }

}  // namespace mmx
