#pragma once
// Scene and scheme files: reading, `--set` overrides, scheme lookup and inlining.
#include <meniscus/params.hpp>

#include <string>
#include <vector>

namespace meniscus {

struct SceneSource {
  json scene;               // the scene with overrides applied and the scheme inlined
  std::string scene_file;   // where the scene came from ("" for inline)
  std::string scheme_file;  // where the scheme came from (scene_file when inline)
};

// Parses a JSON file; syntax errors become InputError with line and column.
json read_json_file(const std::string& path);

// Loads a scene, applies `PATH=VALUE` overrides (VALUE parsed as JSON, else taken as a string),
// finds and inlines the scheme. Overrides under `scheme.` apply after inlining.
SceneSource load_scene(const std::string& path, const std::vector<std::string>& sets);
SceneSource load_scene_json(json scene, const std::string& file, const std::vector<std::string>& sets);

// Applies one dotted-path override to `doc` (numeric components index arrays).
void apply_set(json& doc, const std::string& assignment, const std::string& file);

// Directories searched for `schemes/NAME.json` and `scenes/NAME.json`.
std::vector<std::string> data_dirs();
// The scene the CLI runs when given none.
std::string default_scene_path();
// The schemes in `dir` (a schemes/ folder) whose "tags" hold `tag`, by file stem, sorted: how tests,
// benchmarks and reports pick schemes without a list of names of their own.
std::vector<std::string> tagged_schemes(const std::string& dir, const std::string& tag);

// Parameter tables of the scene and scheme files themselves (drive validation and the schema).
const std::vector<ParamSpec>& scene_keys();
const std::vector<ParamSpec>& scheme_keys();
json json_schema();  // scene + scheme + every plugin's parameters

}  // namespace meniscus
