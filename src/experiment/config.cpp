#include "mmx/experiment/config.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <yaml-cpp/eventhandler.h>

#include "mmx/experiment/yaml_visitors.hpp"

#ifndef MMX_DATA_DIR
#define MMX_DATA_DIR "."
#endif

namespace mmx {

namespace fs = std::filesystem;

namespace {

// Config and heat-source files are small; anything larger is not one (and is not read).
constexpr std::uintmax_t kMaxYamlBytes = std::uintmax_t{16} << 20;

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

// A --set key as problems name it: list indices in brackets (`scene.heat_sources[0].size`).
std::string problemPath(const std::string& key) {
  std::string out;
  for (const std::string& part : splitKey(key))
    out += isIndex(part) && !out.empty() ? "[" + part + "]" : (out.empty() ? "" : ".") + part;
  return out;
}

// The first n parts of a dotted key, joined again.
std::string joinKey(const std::vector<std::string>& parts, std::size_t n) {
  std::string out;
  for (std::size_t i = 0; i < n && i < parts.size(); ++i) out += (i ? "." : "") + parts[i];
  return out;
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
      if (!next.IsMap() && !next.IsSequence()) {
        // A key below a list entry that is a scalar: yaml-cpp's operator[] would throw.
        problems.push_back(o.text + ": " + problemPath(joinKey(parts, i + 1)) +
                           " is a scalar, not a mapping or list, so it has no key '" +
                           parts[i + 1] + "'");
        return false;
      }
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

std::string at(const std::string& file, const YAML::Mark& m) {
  if (m.line < 0) return file;
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

// YAML that yaml-cpp accepts but would misread: a key given twice (the first one wins in
// yaml-cpp, the last in most other readers), anywhere in the tree.
void findDuplicateKeys(const YAML::Node& node, const std::string& prefix, const std::string& file,
                       std::vector<std::string>& problems) {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      findDuplicateKeys(node[i], prefix + "[" + std::to_string(i) + "]", file, problems);
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, YAML::Mark> first;
  for (const auto& kv : node) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    const auto [it, fresh] = first.emplace(key, kv.first.Mark());
    if (!fresh) {
      problems.push_back(at(file, kv.first.Mark()) + ": key '" + path +
                         "': given twice (first at " + at(file, it->second) +
                         "); give each key once");
      continue;
    }
    findDuplicateKeys(kv.second, path, file, problems);
  }
}

// Where each document of a YAML stream starts (events otherwise ignored).
struct DocumentStarts : YAML::EventHandler {
  std::vector<YAML::Mark> marks;
  void OnDocumentStart(const YAML::Mark& m) override { marks.push_back(m); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// Reads one YAML document from a regular file of bounded size. Throws ConfigFileError
// (exit 3) for a file that cannot be read; YAML problems go to `problems` (exit 2).
YAML::Node loadYamlFile(const std::string& file, std::vector<std::string>& problems) {
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  if (!fs::exists(st)) throw ConfigFileError(file + ": no such file");
  if (fs::is_directory(st)) throw ConfigFileError(file + ": is a directory, expected a YAML file");
  if (!fs::is_regular_file(st))
    throw ConfigFileError(file +
                          ": is not a regular file (a device or pipe?), expected a YAML file");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (!ec && size > kMaxYamlBytes) {
    throw ConfigFileError(file + ": " + std::to_string(size) + " bytes, larger than the " +
                          std::to_string(kMaxYamlBytes >> 20) + " MiB a config file may have");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in.good()) throw ConfigFileError(file + ": cannot be opened for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigFileError(file + ": read error");
  try {
    // Count the documents with the event parser, at most two: YAML::LoadAll never returns on
    // a document that starts with ',' (yaml-cpp 0.7 makes no progress there).
    DocumentStarts starts;
    {
      std::istringstream events(text.str());
      YAML::Parser parser(events);
      if (parser.HandleNextDocument(starts)) parser.HandleNextDocument(starts);
    }
    if (starts.marks.size() > 1) {
      if (starts.marks[1].pos == starts.marks[0].pos) {
        problems.push_back(at(file, starts.marks[0]) + ": not valid YAML: unexpected ','");
      } else {
        problems.push_back(at(file, starts.marks[1]) +
                           ": a second YAML document (after '---'); a config file holds one");
      }
      return YAML::Node();
    }
    const YAML::Node doc = YAML::Load(text.str());
    findDuplicateKeys(doc, "", file, problems);
    return doc;
  } catch (const YAML::Exception& e) {
    problems.push_back(at(file, e.mark) + ": not valid YAML: " + e.msg);
    return YAML::Node();
  }
}

// Records which file set every key of `node` (dotted paths, list items as [i]); a scalar or
// list replaces what an included file had below it.
void recordFiles(const YAML::Node& node, const std::string& prefix, const std::string& file,
                 std::map<std::string, std::string>& file_of) {
  if (!prefix.empty()) {
    if (!node.IsMap()) {
      for (auto it = file_of.lower_bound(prefix); it != file_of.end();) {
        const std::string& k = it->first;
        if (k.rfind(prefix, 0) != 0) break;
        const bool below =
            k.size() > prefix.size() && (k[prefix.size()] == '.' || k[prefix.size()] == '[');
        it = below ? file_of.erase(it) : std::next(it);
      }
    }
    file_of[prefix] = file;
  }
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
      recordFiles(kv.second, prefix.empty() ? key : prefix + "." + key, file, file_of);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      recordFiles(node[i], prefix + "[" + std::to_string(i) + "]", file, file_of);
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

// Deep merge: keys of `over` replace those of `base`, mappings merge key by key. Nodes are
// shared, not cloned, so that they keep their line and column for messages.
YAML::Node merged(YAML::Node base, const YAML::Node& over) {
  if (!base.IsMap() || !over.IsMap()) return over;
  for (const auto& kv : over) {
    const std::string key = kv.first.as<std::string>("");
    base[key] = base[key] ? merged(base[key], kv.second) : kv.second;
  }
  return base;
}

// Reads a config file and the files it includes (`include: other.yaml`, relative to it);
// the including file's keys win. Paths in an included file are resolved against the
// including file's folder, so keep path keys in the top file. `file_of` learns which file
// set each key, so that a problem is reported in the file that holds it.
YAML::Node loadWithIncludes(const std::string& file, std::vector<std::string>& problems,
                            std::map<std::string, std::string>& file_of, int depth = 0) {
  YAML::Node root = loadYamlFile(file, problems);
  if (root && !root.IsNull() && !root.IsMap()) {
    problems.push_back(at(file, root.Mark()) +
                       ": expected a mapping of config keys (section: key: value), got " +
                       (root.IsSequence() ? "a list" : "'" + root.Scalar() + "'"));
    return YAML::Node();
  }
  if (!problems.empty() || !root.IsMap() || !root["include"]) {
    recordFiles(root, "", file, file_of);
    return root;
  }
  const YAML::Node inc = root["include"];
  if (!inc.IsScalar() || inc.Scalar().empty()) {
    problems.push_back(at(file, inc.Mark()) +
                       ": key 'include': expected the path of another config file");
    return root;
  }
  if (depth > 8) {
    problems.push_back(at(file, inc.Mark()) +
                       ": key 'include': more than 8 nested includes (a cycle?)");
    return root;
  }
  const std::string path = resolvePath(inc.Scalar(), fs::path(file).parent_path());
  YAML::Node base;
  try {
    base = loadWithIncludes(path, problems, file_of, depth + 1);
  } catch (const ConfigFileError& e) {
    throw ConfigFileError(at(file, inc.Mark()) + ": key 'include': " + e.what());
  }
  root.remove("include");
  recordFiles(root, "", file, file_of);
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
    root = loadWithIncludes(file, ctx.problems, ctx.file_of);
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
    bool applied = false;
    try {
      applied = applyOverride(root, o, value, ctx.problems);
    } catch (const YAML::Exception& e) {
      // A tree shape applyOverride does not foresee: still a problem with this --set.
      ctx.problems.push_back(o.text + ": cannot be applied (" + e.msg + ")");
    }
    if (applied) ctx.override_of[problemPath(o.key)] = o.text;
    mesh_overridden |= o.key == "scene.mesh";
    sources_overridden |= o.key == "scene.heat_sources_file";
  }

  ExperimentConfig config;
  YamlReader reader(root, "", ctx);
  config.visit(reader);
  reader.finish();
  // The strategy-tied thermal association (MODEL.md sect. 7): the naive one for MI+MI, as
  // the paper describes its baseline, the dependent one otherwise. Resolved here so that the
  // config written beside the results says which one ran.
  if (config.map.thermal_association == ThermalAssociation::kStrategy)
    config.map.thermal_association = config.planner.strategy == Strategy::kMiMi
                                         ? ThermalAssociation::kFirstOccupied
                                         : ThermalAssociation::kDependent;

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

  const std::size_t inline_sources = config.scene.heat_sources.size();
  std::string sources_file;
  if (!config.scene.heat_sources_file.empty() && ctx.problems.empty()) {
    sources_file = config.scene.heat_sources_file;
    ReadContext hctx;
    hctx.file = sources_file;
    YAML::Node list;
    try {
      list = loadYamlFile(sources_file, hctx.problems);
    } catch (const ConfigFileError& e) {
      const auto o = ctx.override_of.find("scene.heat_sources_file");
      throw ConfigFileError(
          (o != ctx.override_of.end() ? o->second : ctx.fileOf("scene.heat_sources_file")) +
          ": key 'scene.heat_sources_file': " + e.what());
    }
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
  // Source names key the metrics: each must be unique, across the file and the config.
  std::size_t first = 0, second = 0;
  {
    std::map<std::string, std::size_t> index_of;
    const auto& hs = config.scene.heat_sources;
    for (std::size_t i = 0; i < hs.size() && second == 0; ++i) {
      const auto [it, fresh] = index_of.emplace(hs[i].name, i);
      if (!fresh) first = it->second, second = i;
    }
  }
  if (ctx.problems.empty() && second > 0) {
    const std::string dup = config.scene.heat_sources[second].name;
    const auto where = [&](std::size_t i) {
      return i < inline_sources
                 ? "scene.heat_sources[" + std::to_string(i) + "]"
                 : sources_file + ": heat_sources[" + std::to_string(i - inline_sources) + "]";
    };
    const std::string key = "scene.heat_sources[" + std::to_string(second) + "].name";
    std::string file = second < inline_sources ? ctx.fileOf(key) : sources_file;
    if (second < inline_sources && ctx.override_of.empty() && root["scene"].IsMap() &&
        root["scene"]["heat_sources"].IsSequence()) {
      const YAML::Node n = root["scene"]["heat_sources"][second];
      if (n.IsMap() && n["name"]) file = at(file, n["name"].Mark());
    }
    ctx.problems.push_back(
        (file.empty() ? std::string() : file + ": ") + "key '" +
        (second < inline_sources
             ? key
             : "heat_sources[" + std::to_string(second - inline_sources) + "].name") +
        "': the name '" + dup + "' is already used by " + where(first) +
        "; heat-source names must be unique");
  }

  if (!ctx.problems.empty()) throw ConfigError(ctx.problems);
  return config;
}

std::vector<std::string> configWarnings(const ExperimentConfig& config) {
  std::vector<std::string> out;
  // The deep-return rule (MapConfig::surface_margin0) assumes range noise moves a return by
  // less than its margin; with noisier returns, strays from a surface beside a cell mark it a
  // surface, and a door only a cell wider than the inflated vehicle closes.
  const CameraConfig& tof = config.sensors.tof;
  const MapConfig& map = config.map;
  const double tol = 1e-12;
  if (config.sensors.noise && (map.surface_margin0 < 2.0 * tof.noise_sigma0 - tol ||
                               map.surface_margin_per_m < 2.0 * tof.noise_sigma_per_m - tol)) {
    std::ostringstream s;
    s << "map.surface_margin0 = " << map.surface_margin0
      << " and map.surface_margin_per_m = " << map.surface_margin_per_m
      << " are below 2 sigma of the ToF range noise (sensors.tof.noise_sigma0 = "
      << tof.noise_sigma0 << ", noise_sigma_per_m = " << tof.noise_sigma_per_m
      << "): returns that noise carried into a neighbouring cell will mark it a surface, never "
         "clear for flight (narrow doors may close); expected at least "
      << 2.0 * tof.noise_sigma0 << " and " << 2.0 * tof.noise_sigma_per_m;
    out.push_back(s.str());
  }
  return out;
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
