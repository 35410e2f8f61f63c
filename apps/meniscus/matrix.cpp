// The scheme-comparison matrix: expands a matrix file into cells (a full product of axes, or an
// explicit list), runs each cell as its own `meniscus run` process, and gathers their summaries.
#include "matrix.hpp"

#include <meniscus/error.hpp>
#include <meniscus/machine.hpp>
#include <meniscus/output.hpp>
#include <meniscus/params.hpp>
#include <meniscus/run.hpp>
#include <meniscus/scene.hpp>
#include <meniscus/signals.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

extern char** environ;

namespace fs = std::filesystem;

namespace meniscus {
namespace {


struct Axis {
  std::string path;   // dotted scene path, or a bundle axis whose values carry their own sets
  std::string label;  // column name in matrix.csv and the charts
};

struct Cell {
  std::string id;
  json axes = json::object();     // axis path -> value shown (a scalar, or a bundle's name)
  std::vector<std::string> sets;  // --set PATH=VALUE of this cell (common sets first)
  // results
  std::string status = "pending", reason;
  json summary;  // the cell's summary.json (null until it has one)
  double wall_s = 0;
};

struct Matrix {
  std::string file, name, scene;  // scene: absolute path
  std::vector<Axis> axes;
  std::vector<Cell> cells;
  double time_limit_s = 1800;
  int threads_per_cell = 1;
  json charts = json::object();
  json definition;  // the matrix file as read, scene made absolute (stored in matrix.json for --collect)
};

std::string shell_quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,+") == std::string::npos)
    return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string find_scene(const std::string& given, const std::string& matrix_file) {
  std::vector<fs::path> tries = {fs::path(matrix_file).parent_path() / given, fs::path(given)};
  for (auto& d : data_dirs()) {
    tries.push_back(fs::path(d) / "scenes" / given);
    tries.push_back(fs::path(d) / "scenes" / (given + ".json"));
  }
  for (auto& t : tries)
    if (fs::is_regular_file(t)) return fs::canonical(t).string();
  throw InputError(matrix_file, "/scene", "a scene file (relative to the matrix file, the working folder or scenes/)",
                   "'" + given + "', which is not found");
}

// An axis value: a scalar (or array) set at the axis path, or a bundle {"name": ..., "set": {path: value}}.
void add_value(Cell& c, const std::string& path, const json& v, const std::string& file, const std::string& ptr) {
  if (v.is_object()) {
    if (!v.contains("name") || !v["name"].is_string() || !v.contains("set") || !v["set"].is_object())
      throw InputError(file, ptr, "a value, or a bundle {\"name\": label, \"set\": {PATH: VALUE, ...}}", v.dump());
    for (auto& k : v.items())
      if (k.key() != "name" && k.key() != "set")
        throw InputError(file, ptr + "/" + k.key(), "only the keys name and set in a bundle", "'" + k.key() + "'",
                         nearest_names(k.key(), {"name", "set"}));
    c.axes[path] = v["name"];
    for (auto& s : v["set"].items()) c.sets.push_back(s.key() + "=" + s.value().dump());
  } else {
    c.axes[path] = v;
    c.sets.push_back(path + "=" + v.dump());
  }
}

Matrix read_matrix(const std::string& file, json def) {
  using T = ParamType;
  static const std::vector<ParamSpec> keys = {
      P("name", T::String, "short name (default: the file name)").def(""),
      P("description", T::String, "what the matrix compares").def(""),
      P("scene", T::String, "scene file: relative to the matrix file, the working folder, or a name in scenes/"),
      P("axes", T::Any, "full product: [{\"path\": scene path, \"values\": [...], \"label\": column name}] or {path: [values]}")
          .optional(),
      P("cells", T::Any, "explicit list instead of axes: [{path: value, ...}, ...]").optional(),
      P("set", T::Any, "overrides common to every cell: {path: value} or [\"PATH=VALUE\"]").def(json::object()),
      P("labels", T::Any, "column names for axis paths: {path: label}").def(json::object()),
      P("time_limit_s", T::Number, "wall-clock limit of one cell; a cell past it is stopped and recorded as timeout").unit("s").min(0, true).def(1800.0),
      P("threads_per_cell", T::Integer, "OpenMP threads of each cell").min(1).def(1),
      P("charts", T::Any, "chart settings passed to apps/plot/charts.py (error, cost, series, group, stability, convergence)")
          .def(json::object()),
  };
  if (!def.is_object()) throw InputError(file, "", "a JSON object", def.dump().substr(0, 60));
  Params p = validate_params(keys, def, file, "");
  Matrix m;
  m.file = file;
  m.name = p.str("name").empty() ? fs::path(file).stem().string() : p.str("name");
  m.scene = find_scene(p.str("scene"), file);
  def["scene"] = m.scene;
  m.definition = def;
  m.time_limit_s = p.num("time_limit_s");
  m.threads_per_cell = p.integer("threads_per_cell");
  m.charts = p.raw("charts");
  if (!m.charts.is_object()) throw InputError(file, "/charts", "an object", m.charts.dump());

  std::vector<std::string> common;
  const json& set = p.raw("set");
  if (set.is_object()) {
    for (auto& s : set.items()) common.push_back(s.key() + "=" + s.value().dump());
  } else if (set.is_array()) {
    for (std::size_t i = 0; i < set.size(); ++i) {
      if (!set[i].is_string() || set[i].get<std::string>().find('=') == std::string::npos)
        throw InputError(file, "/set/" + std::to_string(i), "a string PATH=VALUE", set[i].dump());
      common.push_back(set[i].get<std::string>());
    }
  } else {
    throw InputError(file, "/set", "an object {path: value} or an array of \"PATH=VALUE\"", set.dump());
  }
  const json& labels = p.raw("labels");
  if (!labels.is_object()) throw InputError(file, "/labels", "an object {path: label}", labels.dump());
  auto label_of = [&](const std::string& path) {
    return labels.contains(path) && labels[path].is_string() ? labels[path].get<std::string>() : path;
  };

  const bool has_axes = p.has("axes"), has_cells = p.has("cells");
  if (has_axes == has_cells)
    throw InputError(file, "", "exactly one of 'axes' (a full product) and 'cells' (an explicit list)",
                     has_axes ? "both" : "neither");
  if (has_axes) {
    const json& ax = p.raw("axes");
    std::vector<std::pair<std::string, json>> list;  // path, values
    std::vector<std::string> ptrs;
    if (ax.is_array()) {
      static const std::vector<ParamSpec> akeys = {
          P("path", T::String, "dotted scene path the axis sets (e.g. kernel, dx, scheme.stages.4.equations.0.h_factor)"),
          P("values", T::Any, "the values: numbers, strings, or bundles {\"name\", \"set\": {path: value}}"),
          P("label", T::String, "column name (default: the path)").def(""),
      };
      for (std::size_t i = 0; i < ax.size(); ++i) {
        const std::string ptr = "/axes/" + std::to_string(i);
        Params ap = validate_params(akeys, ax[i], file, ptr);
        list.push_back({ap.str("path"), ap.raw("values")});
        ptrs.push_back(ptr + "/values");
        m.axes.push_back({ap.str("path"), ap.str("label").empty() ? label_of(ap.str("path")) : ap.str("label")});
      }
    } else if (ax.is_object()) {
      for (auto& a : ax.items()) {
        list.push_back({a.key(), a.value()});
        ptrs.push_back("/axes/" + a.key());
        m.axes.push_back({a.key(), label_of(a.key())});
      }
    } else {
      throw InputError(file, "/axes", "an array of {path, values} or an object {path: [values]}", ax.dump().substr(0, 60));
    }
    if (list.empty()) throw InputError(file, "/axes", "at least one axis", "none");
    std::size_t total = 1;
    for (std::size_t a = 0; a < list.size(); ++a) {
      if (!list[a].second.is_array() || list[a].second.empty())
        throw InputError(file, ptrs[a], "a non-empty array of values", list[a].second.dump().substr(0, 60));
      total *= list[a].second.size();
      if (total > 100000) throw InputError(file, "/axes", "at most 100000 cells", "more");
    }
    // Full product, the first axis slowest.
    for (std::size_t lin = 0; lin < total; ++lin) {
      Cell c;
      c.sets = common;
      std::size_t rem = lin, stride = total;
      for (std::size_t a = 0; a < list.size(); ++a) {
        stride /= list[a].second.size();
        const std::size_t k = rem / stride;
        rem %= stride;
        add_value(c, list[a].first, list[a].second[k], file, ptrs[a] + "/" + std::to_string(k));
      }
      m.cells.push_back(std::move(c));
    }
  } else {
    const json& cl = p.raw("cells");
    if (!cl.is_array() || cl.empty()) throw InputError(file, "/cells", "a non-empty array of {path: value} objects", cl.dump().substr(0, 60));
    std::vector<std::string> seen;
    for (std::size_t i = 0; i < cl.size(); ++i) {
      const std::string ptr = "/cells/" + std::to_string(i);
      if (!cl[i].is_object()) throw InputError(file, ptr, "an object {path: value}", cl[i].dump().substr(0, 60));
      Cell c;
      c.sets = common;
      for (auto& kv : cl[i].items()) {
        add_value(c, kv.key(), kv.value(), file, ptr + "/" + kv.key());
        if (std::find(seen.begin(), seen.end(), kv.key()) == seen.end()) {
          seen.push_back(kv.key());
          m.axes.push_back({kv.key(), label_of(kv.key())});
        }
      }
      m.cells.push_back(std::move(c));
    }
  }
  for (std::size_t i = 0; i < m.cells.size(); ++i) m.cells[i].id = fmt::format("c{:04d}", i);
  return m;
}

// The path exists in the resolved scene of the first cell: a misspelt axis path is an input error
// here rather than a matrix of failed cells.
void check_paths(const Matrix& m, const std::vector<std::string>& plugins) {
  RunOptions ro;
  ro.scene = m.scene;
  ro.plugins = plugins;
  ro.sets = m.cells.front().sets;
  json resolved;
  try {
    resolved = json::parse(check_scene(ro));
  } catch (const InputError& e) {
    // An error at a path the cell sets is the axis's: say so, with the scene's own expected/found.
    for (auto& s : m.cells.front().sets) {
      const std::string path = s.substr(0, s.find('='));
      std::string ptr = "/" + path;
      std::replace(ptr.begin(), ptr.end(), '.', '/');
      if (e.pointer == ptr || e.pointer.rfind(ptr + "/", 0) == 0)
        throw InputError(m.file, "/axes", e.expected + " (at " + e.pointer + " of " + e.file + ")",
                         "'" + path + "' set to " + s.substr(s.find('=') + 1) + ": " + e.found, e.suggestions);
    }
    throw InputError(m.file, "/cells/0", "a first cell that passes `meniscus check`", std::string(e.what()));
  }
  std::set<std::string> paths;
  for (auto& s : m.cells.front().sets) paths.insert(s.substr(0, s.find('=')));
  for (auto& path : paths) {
    const json* at = &resolved;
    std::string walked;
    std::stringstream ss(path);
    std::string part;
    while (std::getline(ss, part, '.')) {
      const json* next = nullptr;
      if (at->is_object() && at->contains(part)) next = &(*at)[part];
      else if (at->is_array() && !part.empty() && std::all_of(part.begin(), part.end(), ::isdigit) && std::stoul(part) < at->size())
        next = &(*at)[std::stoul(part)];
      // "scheme" resolves to the inlined scheme object; a name or file is what the axis sets.
      if (!next && !(walked.empty() && part == "scheme")) {
        std::vector<std::string> names;
        if (at->is_object())
          for (auto& kv : at->items()) names.push_back(kv.key());
        throw InputError(m.file, "/axes", "a scene path that exists in the resolved scene (see `meniscus check`)",
                         "'" + path + "': no '" + part + "' under '" + (walked.empty() ? "(top)" : walked) + "'",
                         nearest_names(part, names));
      }
      if (!next) break;
      at = next;
      walked += (walked.empty() ? "" : ".") + part;
    }
  }
}

std::vector<std::string> cell_args(const Matrix& m, const Cell& c, const std::string& dir, const MatrixOptions& opt) {
  std::vector<std::string> a = {opt.self, "run", m.scene, "--out", dir + "/cells/" + c.id, "--force", "--no-progress",
                                "--threads", std::to_string(m.threads_per_cell)};
  for (auto& p : opt.plugins) { a.push_back("--plugin"); a.push_back(p); }
  for (auto& s : c.sets) { a.push_back("--set"); a.push_back(s); }
  return a;
}

std::string command_line(const std::vector<std::string>& a) {
  std::string s;
  for (auto& x : a) s += (s.empty() ? "" : " ") + shell_quote(x);
  return s;
}

bool read_summary(const std::string& path, json& out) {
  std::ifstream in(path);
  if (!in) return false;
  try {
    out = json::parse(in);
  } catch (const json::exception&) {
    return false;
  }
  return out.is_object() && out.contains("status");
}

// A cell's status and reason are those of its run's summary.json.
void take_summary(Cell& c, const json& s) {
  c.summary = s;
  c.status = s["status"].get<std::string>();
  c.reason = s["unstable_reason"].is_string() ? s["unstable_reason"].get<std::string>() : "";
}

std::string last_error_line(const std::string& log) {
  std::ifstream in(log);
  std::string line, last, err;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.rfind("error:", 0) == 0 || line.rfind("internal error:", 0) == 0) err = line;
  }
  return err.empty() ? last : err;
}

// Status and reason of a finished cell from its exit code, its summary and its log.
void record(Cell& c, const std::string& dir, int wstatus, bool timed_out, double time_limit) {
  const std::string cdir = dir + "/cells/" + c.id;
  json s;
  const bool have = read_summary(cdir + "/summary.json", s);
  c.summary = have ? s : json(nullptr);
  if (timed_out) {
    c.status = "timeout";
    c.reason = fmt::format("ran past the per-cell time limit of {:g} s", time_limit);
    return;
  }
  const int code = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
  if (have && (code == 0 || code == 3 || code == 130 || code == 143)) {
    take_summary(c, s);
    return;
  }
  c.status = "failed";
  if (WIFSIGNALED(wstatus)) c.reason = fmt::format("killed by signal {}", WTERMSIG(wstatus));
  else c.reason = fmt::format("exit code {}: {}", code, last_error_line(dir + "/logs/" + c.id + ".log"));
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char ch : s) o += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return o + "\"";
}

std::string csv_value(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return csv_field(v.get<std::string>());
  if (v.is_number_float()) return fmt::format("{:.10g}", v.get<double>());
  return csv_field(v.dump());
}

void write_results(const Matrix& m, const std::string& dir) {
  std::vector<std::string> metric_names;
  for (auto& c : m.cells)
    if (c.summary.is_object() && c.summary.contains("metrics"))
      for (auto& kv : c.summary["metrics"].items())
        if (std::find(metric_names.begin(), metric_names.end(), kv.key()) == metric_names.end()) metric_names.push_back(kv.key());
  std::sort(metric_names.begin(), metric_names.end());

  static const std::vector<std::string> cols = {"particles", "steps", "t_end", "wall_s", "us_per_particle_step"};
  json rows = json::array();
  std::string csv = "cell";
  for (auto& a : m.axes) csv += "," + csv_field(a.label);
  csv += ",status,reason,t_fail";
  for (auto& c : cols) csv += "," + c;
  for (auto& n : metric_names) csv += "," + csv_field(n);
  csv += "\n";
  for (auto& c : m.cells) {
    const json& s = c.summary;
    const bool have = s.is_object();
    json row = {{"id", c.id}, {"dir", "cells/" + c.id}, {"axes", c.axes}, {"sets", c.sets}, {"status", c.status}, {"reason", c.reason}};
    row["t_fail"] = have && s.contains("unstable_time") ? s["unstable_time"] : json(nullptr);
    for (auto& k : cols) row[k] = have && s.contains(k) ? s[k] : json(nullptr);
    if (have && c.status != "timeout" && c.wall_s > 0 && row["wall_s"].is_null()) row["wall_s"] = c.wall_s;
    row["metrics"] = have && s.contains("metrics") ? s["metrics"] : json::object();
    rows.push_back(row);
    csv += c.id;
    for (auto& a : m.axes) csv += "," + csv_value(c.axes.contains(a.path) ? c.axes[a.path] : json(nullptr));
    csv += "," + c.status + "," + csv_field(c.reason) + "," + csv_value(row["t_fail"]);
    for (auto& k : cols) csv += "," + csv_value(row[k]);
    for (auto& n : metric_names) csv += "," + csv_value(row["metrics"].contains(n) ? row["metrics"][n] : json(nullptr));
    csv += "\n";
  }
  json axes = json::array(), labels = json::object();
  for (auto& a : m.axes) {
    axes.push_back(a.path);
    labels[a.path] = a.label;
  }
  std::map<std::string, int> counts;
  for (auto& c : m.cells) ++counts[c.status];
  json out = {{"matrix", m.file}, {"name", m.name}, {"scene", m.scene}, {"axes", axes}, {"labels", labels},
              {"charts", m.charts}, {"counts", counts}, {"cells", rows}, {"definition", m.definition}};
  write_file_atomic(dir + "/matrix.json", out.dump(2) + "\n");
  write_file_atomic(dir + "/matrix.csv", csv);
}

std::string charts_script() {
  for (auto& d : data_dirs()) {
    fs::path p = fs::path(d) / "apps" / "plot" / "charts.py";
    if (fs::is_regular_file(p)) return p.string();
  }
  return "";
}

std::string duration(double s) {
  if (!(s >= 0) || s > 1e7) return "?";
  if (s < 90) return fmt::format("{:.0f} s", s);
  if (s < 5400) return fmt::format("{:.0f} min {:02.0f} s", std::floor(s / 60), std::fmod(s, 60));
  return fmt::format("{:.1f} h", s / 3600);
}

int make_charts(const std::string& dir) {
  const int rc = plot_dir(dir, {});
  if (rc != 0) spdlog::warn("charts not made (exit {}): see the message above; `meniscus plot {}` remakes them", rc, dir);
  return rc;
}

int collect(const MatrixOptions& opt) {
  const std::string dir = opt.collect;
  json stored;
  Matrix m;
  if (!opt.file.empty()) {
    m = read_matrix(opt.file, read_json_file(opt.file));
  } else {
    const std::string mj = dir + "/matrix.json";
    if (!fs::is_regular_file(mj))
      throw InputError("--collect", "", "a folder written by `meniscus matrix` (or --plan), holding matrix.json", "'" + dir + "'");
    stored = read_json_file(mj);
    if (!stored.contains("definition") || !stored.contains("matrix"))
      throw InputError(mj, "/definition", "the matrix definition stored by `meniscus matrix`", "nothing");
    m = read_matrix(stored["matrix"].get<std::string>(), stored["definition"]);
  }
  int done = 0;
  for (auto& c : m.cells) {
    json s;
    if (read_summary(dir + "/cells/" + c.id + "/summary.json", s)) {
      take_summary(c, s);
      ++done;
    } else if (fs::exists(dir + "/logs/" + c.id + ".log")) {
      c.status = "failed";
      c.reason = last_error_line(dir + "/logs/" + c.id + ".log");
    }
  }
  write_results(m, dir);
  fmt::print("{}: collected {} of {} cells -> {}/matrix.csv\n", m.name, done, m.cells.size(), fs::absolute(dir).string());
  if (opt.charts) make_charts(dir);
  return 0;
}

}  // namespace

int plot_dir(const std::string& dir, const std::vector<std::string>& extra) {
  const std::string script = charts_script();
  if (script.empty()) {
    fmt::print(stderr, "error: apps/plot/charts.py not found (set MENISCUS_PATH to the Meniscus source folder)\n");
    return 2;
  }
  const std::string py = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::string cmd = shell_quote(py) + " " + shell_quote(script) + " " + shell_quote(dir);
  for (auto& e : extra) cmd += " " + shell_quote(e);
  std::fflush(nullptr);  // our lines before the script's
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 1;
}

namespace {

// The output folder of a matrix: an earlier matrix there is kept unless --resume (continue it) or
// --force (start afresh), and a changed matrix is never resumed (cells are numbered by their place
// in the product: resuming it would mix them up).
void prepare_matrix_dir(const Matrix& m, const std::string& dir, const MatrixOptions& opt) {
  if (fs::exists(dir + "/matrix.json") && !opt.resume && !opt.force && !opt.plan)
    throw InputError("--out", "", "a new folder, --resume to continue the matrix in it, or --force to start afresh",
                     "'" + dir + "', which holds an earlier matrix");
  if (fs::exists(dir) && !fs::is_directory(dir)) throw InputError("--out", "", "a folder", "'" + dir + "', a file");
  if (opt.resume && fs::exists(dir + "/matrix.json")) {
    json stored = read_json_file(dir + "/matrix.json");
    if (stored.contains("definition") && stored["definition"] != m.definition)
      throw InputError(opt.file, "", "the matrix that " + dir + " was started with (to --resume it)",
                       "a changed matrix file; run it into a new folder, or use --force to start afresh");
  }
  if (opt.force && !opt.resume) {
    std::error_code ec;
    fs::remove_all(dir + "/cells", ec);
    fs::remove_all(dir + "/logs", ec);
    fs::remove_all(dir + "/charts", ec);
  }
  fs::create_directories(dir + "/cells");
  fs::create_directories(dir + "/logs");
}

// --plan: one command line a cell, for a cluster's scheduler, and no cell run here.
int write_plan(const Matrix& m, const std::string& dir, const std::string& adir, const MatrixOptions& opt) {
  std::string plan;
  for (auto& c : m.cells) plan += command_line(cell_args(m, c, adir, opt)) + " > " + shell_quote(adir + "/logs/" + c.id + ".log") + " 2>&1\n";
  write_file_atomic(dir + "/plan.txt", plan);
  write_results(m, dir);
  fmt::print("{}: {} cells, one command a line -> {}/plan.txt\n"
             "  run them with e.g. `parallel -j 8 < {}/plan.txt` or a Slurm array (line $SLURM_ARRAY_TASK_ID),\n"
             "  then `meniscus matrix --collect {}` gathers matrix.csv and the charts.\n",
             m.name, m.cells.size(), adir, adir, adir);
  return 0;
}

// Never more threads at once than the cores this process may use: oversubscribed OpenMP runs wait on
// each other's barriers and slow many-fold (issue 37), where queueing the cells costs nothing.
int job_count(Matrix& m, const MatrixOptions& opt, int cores) {
  if (m.threads_per_cell > cores) {
    spdlog::warn("{}: threads_per_cell {} is more than the {} cores this process may use: each cell runs {} threads",
                 m.name, m.threads_per_cell, cores, cores);
    m.threads_per_cell = cores;
  }
  const int fit = std::max(1, cores / m.threads_per_cell);
  const int jobs = opt.jobs > 0 ? std::min(opt.jobs, fit) : fit;
  if (opt.jobs > jobs)
    spdlog::warn("{}: --jobs {} x {} thread{} a cell would oversubscribe the {} core{} this process may use: {} at once",
                 m.name, opt.jobs, m.threads_per_cell, m.threads_per_cell == 1 ? "" : "s", cores, cores == 1 ? "" : "s", jobs);
  return jobs;
}

// Runs the queued cells as child processes, `jobs` at a time: each is reaped, recorded and written
// to matrix.csv as it ends; a cell over the time limit gets SIGTERM (it checkpoints), then SIGKILL.
class CellPool {
 public:
  CellPool(Matrix& m, const MatrixOptions& opt, std::string dir, std::vector<std::size_t> queue, int jobs, int skipped)
      : m_(m), opt_(opt), dir_(std::move(dir)), adir_(fs::absolute(dir_).string()), queue_(std::move(queue)), jobs_(jobs),
        skipped_(skipped), tty_(opt.progress && isatty(STDERR_FILENO)) {}

  // Returns whether a signal stopped the matrix.
  bool run() {
    StopSignals stop;
    auto last_print = t0_;
    while ((!stopping_ && next_ < queue_.size()) || !running_.empty()) {
      if (StopSignals::received() && !stopping_) {
        stopping_ = true;
        spdlog::warn("{}: stopping: the running cells checkpoint and stop; `--resume` continues", m_.name);
        for (auto& r : running_) kill(r.pid, SIGINT);
      }
      while (!stopping_ && next_ < queue_.size() && static_cast<int>(running_.size()) < jobs_) launch(queue_[next_++]);
      reap();
      const auto now = std::chrono::steady_clock::now();
      if (tty_ && now - last_print > std::chrono::seconds(1)) {
        last_print = now;
        fmt::print(stderr, "\rmatrix {}: {} of {} done, {} running, {} not ok, {:.0f} s elapsed, ETA {}   ", m_.name, done_ + skipped_,
                   m_.cells.size(), running_.size(), failed_, std::chrono::duration<double>(now - t0_).count(),
                   duration(eta(running_.size())));
      }
      if (!running_.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (tty_) fmt::print(stderr, "\r{:<100}\r", "");
    return stopping_;
  }

  double elapsed_s() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

 private:
  struct Running {
    pid_t pid;
    std::size_t cell;
    std::chrono::steady_clock::time_point start;
    bool term_sent = false, timed_out = false;
  };
  Matrix& m_;
  const MatrixOptions& opt_;
  const std::string dir_, adir_;
  const std::vector<std::size_t> queue_;
  const int jobs_, skipped_;
  const bool tty_;
  const std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::vector<Running> running_;
  std::size_t next_ = 0;
  int done_ = 0, failed_ = 0;
  double done_wall_ = 0;
  bool stopping_ = false;

  // The time left, from the mean wall time of the cells done: those queued, and half of `busy` running.
  double eta(std::size_t busy) const {
    const std::size_t left = queue_.size() - next_;
    return done_ > 0 ? done_wall_ / done_ * (left + 0.5 * busy) / jobs_ : -1;
  }

  void launch(std::size_t ci) {
    auto& c = m_.cells[ci];
    std::error_code ec;
    fs::remove(dir_ + "/cells/" + c.id + "/summary.json", ec);
    auto args = cell_args(m_, c, adir_, opt_);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    const std::string log = adir_ + "/logs/" + c.id + ".log";
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, opt_.self.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
      c.status = "failed";
      c.reason = fmt::format("could not start {}: {}", opt_.self, std::strerror(rc));
      ++done_;
      ++failed_;
      return;
    }
    c.status = "running";
    running_.push_back({pid, ci, std::chrono::steady_clock::now()});
  }

  // Finished cells recorded and reported; cells past the time limit signalled.
  void reap() {
    for (std::size_t k = 0; k < running_.size();) {
      int ws = 0;
      const pid_t r = waitpid(running_[k].pid, &ws, WNOHANG);
      if (r == 0) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - running_[k].start).count();
        if (!running_[k].term_sent && el > m_.time_limit_s) {
          kill(running_[k].pid, SIGTERM);  // the cell writes its checkpoint and summary, then exits
          running_[k].term_sent = running_[k].timed_out = true;
        } else if (running_[k].term_sent && el > m_.time_limit_s + 30) {
          kill(running_[k].pid, SIGKILL);
        }
        ++k;
        continue;
      }
      auto& c = m_.cells[running_[k].cell];
      c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - running_[k].start).count();
      record(c, adir_, ws, running_[k].timed_out, m_.time_limit_s);
      if (stopping_ && c.status == "interrupted") c.reason = "matrix interrupted";
      ++done_;
      done_wall_ += c.wall_s;
      if (c.status != "completed") ++failed_;
      std::string ax;
      for (auto& a : m_.axes)
        if (c.axes.contains(a.path)) ax += fmt::format(" {}={}", a.label, c.axes[a.path].is_string() ? c.axes[a.path].get<std::string>() : c.axes[a.path].dump());
      if (tty_) fmt::print(stderr, "\r{:<100}\r", "");
      fmt::print(stderr, "[{}/{}] {}{}: {} in {:.1f} s{}  (running {}, not ok {}, ETA {})\n", done_ + skipped_, m_.cells.size(), c.id, ax,
                 c.status, c.wall_s, c.reason.empty() ? "" : " - " + c.reason, running_.size() - 1, failed_, duration(eta(running_.size() - 1)));
      running_.erase(running_.begin() + static_cast<long>(k));
      write_results(m_, dir_);  // an interrupted matrix keeps what it has
    }
  }
};

}  // namespace

int run_matrix(const MatrixOptions& opt) {
  if (!opt.collect.empty()) return collect(opt);
  if (opt.file.empty()) throw InputError("", "", "a matrix file: meniscus matrix MATRIX.json", "none");
  Matrix m = read_matrix(opt.file, read_json_file(opt.file));
  const std::string dir = opt.out.empty() ? "runs/matrix_" + m.name : opt.out;
  check_paths(m, opt.plugins);
  prepare_matrix_dir(m, dir, opt);
  const std::string adir = fs::absolute(dir).string();
  if (opt.plan) return write_plan(m, dir, adir, opt);

  // Cells already complete (resume) are taken as they are.
  std::vector<std::size_t> queue;
  int skipped = 0;
  for (std::size_t i = 0; i < m.cells.size(); ++i) {
    auto& c = m.cells[i];
    json s;
    if (opt.resume && read_summary(dir + "/cells/" + c.id + "/summary.json", s) && s["status"] != "interrupted") {
      take_summary(c, s);
      ++skipped;
    } else {
      queue.push_back(i);
    }
  }
  const int cores = usable_cores();
  const int jobs = job_count(m, opt, cores);
  spdlog::info("{}: {} cells ({} to run{}), {} job{} x {} thread{} on {} core{}, scene {} -> {}", m.name, m.cells.size(),
               queue.size(), skipped ? fmt::format(", {} complete already", skipped) : "", jobs, jobs == 1 ? "" : "s",
               m.threads_per_cell, m.threads_per_cell == 1 ? "" : "s", cores, cores == 1 ? "" : "s", m.scene, adir);
  write_results(m, dir);

  CellPool pool(m, opt, dir, std::move(queue), jobs, skipped);
  const bool stopped = pool.run();
  write_results(m, dir);
  std::map<std::string, int> counts;
  for (auto& c : m.cells) ++counts[c.status];
  std::string cs;
  for (auto& [k, v] : counts) cs += fmt::format("{}{} {}", cs.empty() ? "" : ", ", v, k);
  fmt::print("{}: {} cells: {} in {:.1f} s -> {}/matrix.csv\n", m.name, m.cells.size(), cs, pool.elapsed_s(), adir);
  if (stopped) return StopSignals::exit_code();
  if (opt.charts) make_charts(dir);
  return 0;
}

}  // namespace meniscus
