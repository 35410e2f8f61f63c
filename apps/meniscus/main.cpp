// The `meniscus` command line: run, check, matrix, plot, plugins, schema.
#include "matrix.hpp"

#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>
#include <meniscus/run.hpp>
#include <meniscus/scene.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <thread>

using namespace meniscus;

namespace {

std::string wrap_text(const std::string& s, std::size_t indent, std::size_t width = 100) {
  std::string out, line;
  std::size_t pos = 0;
  while (pos < s.size()) {
    std::size_t sp = s.find(' ', pos);
    if (sp == std::string::npos) sp = s.size();
    std::string word = s.substr(pos, sp - pos);
    if (!line.empty() && line.size() + 1 + word.size() + indent > width) {
      out += std::string(indent, ' ') + line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    pos = sp + 1;
  }
  if (!line.empty()) out += std::string(indent, ' ') + line + "\n";
  return out;
}

json plugins_json() {
  json out = json::object();
  for (auto kind : all_plugin_kinds()) {
    json arr = json::array();
    for (auto* e : Registry::instance().entries(kind)) {
      json params = json::array();
      for (auto& p : e->info.params) {
        json pj = {{"name", p.name}, {"type", to_string(p.type)}, {"doc", p.doc}};
        if (!p.unit.empty()) pj["unit"] = p.unit;
        if (!p.default_value.is_null()) pj["default"] = p.default_value;
        else pj["required"] = !p.optional;
        if (p.min) pj[p.min_exclusive ? "exclusive_min" : "min"] = *p.min;
        if (p.max) pj["max"] = *p.max;
        if (!p.choices.empty()) pj["choices"] = p.choices;
        params.push_back(pj);
      }
      arr.push_back({{"id", e->info.id}, {"doc", e->info.doc}, {"reference", e->info.reference},
                     {"origin", e->info.origin}, {"params", params}});
    }
    out[to_string(kind)] = arr;
  }
  return out;
}

void print_plugins() {
  json all = plugins_json();
  for (auto kind : all_plugin_kinds()) {
    fmt::print("== {}s ==\n", to_string(kind));
    for (auto& e : all[to_string(kind)]) {
      fmt::print("{}{}\n", e["id"].get<std::string>(),
                 e["origin"] == "built-in" ? "" : "  [" + e["origin"].get<std::string>() + "]");
      std::cout << wrap_text(e["doc"].get<std::string>(), 4);
      if (!e["reference"].get<std::string>().empty()) std::cout << wrap_text("Reference: " + e["reference"].get<std::string>(), 4);
      for (auto& p : e["params"]) {
        std::string line = fmt::format("{} ({}", p["name"].get<std::string>(), p["type"].get<std::string>());
        if (p.contains("unit")) line += ", " + p["unit"].get<std::string>();
        line += ")";
        if (p.contains("default")) line += " = " + p["default"].dump();
        else if (p.value("required", false)) line += " [required]";
        if (p.contains("min")) line += fmt::format(" min {}", p["min"].dump());
        if (p.contains("exclusive_min")) line += fmt::format(" > {}", p["exclusive_min"].dump());
        if (p.contains("max")) line += fmt::format(" max {}", p["max"].dump());
        if (p.contains("choices")) line += " one of " + p["choices"].dump();
        line += ": " + p["doc"].get<std::string>();
        std::cout << wrap_text(line, 6);
      }
    }
    fmt::print("\n");
  }
}

}  // namespace

// libgomp reads its barrier spin count once, when it loads, before main. Its default (300000 spins) holds a
// core long enough that two runs sharing the cores wait on each other's spinning threads and slow many-fold;
// 300 spins cost a lone run 1.5-5% in two measurements (docs/performance.md, bench/contention.sh). Unless the user chose a
// wait policy or spin count, the process sets one and starts itself again.
static void short_openmp_spin(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  if (setenv("GOMP_SPINCOUNT", "300", 1) != 0) return;
  execv("/proc/self/exe", argv);  // returns only on failure: go on with libgomp's default
  unsetenv("GOMP_SPINCOUNT");
}

int main(int argc, char** argv) {
  short_openmp_spin(argv);
  CLI::App app{"Meniscus: SPH multiphase flow with surface tension"};
  app.require_subcommand(0, 1);
  std::string log_level = "info";
  std::vector<std::string> plugin_libs;
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();

  RunOptions opt;
  auto* run = app.add_subcommand("run", "run a scene (default: scenes/square_droplet.json)");
  run->add_option("scene", opt.scene, "scene JSON file");
  run->add_option("--out", opt.out, "output folder (default: runs/<scene name>)");
  run->add_option("--set", opt.sets, "override a scene value: PATH=VALUE (VALUE parsed as JSON, else a string)")->take_all();
  run->add_option("--threads", opt.threads, "OpenMP threads (default: OMP_NUM_THREADS, else the cores this process may use: affinity mask, cgroup quota)");
  run->add_option("--plugin", opt.plugins, "load an external plugin library (.so)")->take_all();
  run->add_option("--log-level", log_level, "trace, debug, info, warn, error, off");
  run->add_flag("--force", opt.force, "overwrite an earlier run in the output folder");
  run->add_option("--restart", opt.restart, "continue from a checkpoint file (its scene; --set still applies)");
  run->add_option("--checkpoint-every", opt.checkpoint_every, "simulated time between checkpoints (DIR/checkpoint.bin)");
  bool no_progress = false;
  run->add_flag("--no-progress", no_progress, "no progress line on the terminal");

  auto* check = app.add_subcommand("check", "validate a scene and print it fully resolved");
  check->add_option("scene", opt.scene, "scene JSON file")->required();
  check->add_option("--set", opt.sets, "override a scene value: PATH=VALUE")->take_all();
  check->add_option("--plugin", opt.plugins, "load an external plugin library (.so)")->take_all();

  MatrixOptions mopt;
  auto* matrix = app.add_subcommand("matrix", "run a scheme-comparison matrix: one `meniscus run` per cell, in parallel");
  matrix->add_option("matrix", mopt.file, "matrix JSON file (optional with --collect)");
  matrix->add_option("--out", mopt.out, "output folder (default: runs/matrix_<name>)");
  matrix->add_option("--jobs,-j", mopt.jobs, "cells run at once (default and most: usable cores / threads_per_cell)");
  matrix->add_flag("--resume", mopt.resume, "skip cells whose summary.json is complete; rerun the others");
  matrix->add_flag("--force", mopt.force, "start afresh in a folder holding an earlier matrix");
  matrix->add_flag("--plan", mopt.plan, "write plan.txt (one `meniscus run` command per cell) and matrix.json, run nothing");
  matrix->add_option("--collect", mopt.collect, "gather the cells of this matrix folder into matrix.csv and the charts");
  bool no_charts = false;
  matrix->add_flag("--no-charts", no_charts, "do not make the charts at the end");
  matrix->add_option("--plugin", mopt.plugins, "external plugin library (.so), passed on to every cell")->take_all();
  matrix->add_flag("--no-progress", no_progress, "no progress line on the terminal");

  std::string plot_target;
  std::vector<std::string> plot_args;
  auto* plot = app.add_subcommand("plot", "remake the charts of a run or matrix folder (into DIR/charts)");
  plot->add_option("dir", plot_target, "run or matrix folder")->required();
  plot->add_option("args", plot_args, "options for apps/plot/charts.py (after --), e.g. -- --series max_speed");
  plot->allow_extras();

  auto* plugins = app.add_subcommand("plugins", "list every registered plugin with its parameters");
  bool as_json = false;
  plugins->add_flag("--json", as_json, "machine-readable output");
  plugins->add_option("--plugin", opt.plugins, "load an external plugin library (.so) first")->take_all();

  auto* schema = app.add_subcommand("schema", "print the JSON Schema of scene and scheme files");
  schema->add_option("--plugin", opt.plugins, "load an external plugin library (.so) first")->take_all();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  auto logger = spdlog::stderr_color_mt("meniscus");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%l] %v");
  spdlog::set_level(spdlog::level::from_str(log_level));

  try {
    if (*plugins) {
      for (auto& p : opt.plugins) Registry::instance().load_library(p, "--plugin", "");
      if (as_json) std::cout << plugins_json().dump(2) << "\n";
      else print_plugins();
      return 0;
    }
    if (*schema) {
      for (auto& p : opt.plugins) Registry::instance().load_library(p, "--plugin", "");
      std::cout << json_schema().dump(2) << "\n";
      return 0;
    }
    if (*matrix) {
      mopt.charts = !no_charts;
      mopt.progress = !no_progress;
      std::error_code ec;
      mopt.self = std::filesystem::read_symlink("/proc/self/exe", ec).string();
      if (ec) mopt.self = argv[0];
      return run_matrix(mopt);
    }
    if (*plot) {
      auto extra = plot->remaining();
      plot_args.insert(plot_args.end(), extra.begin(), extra.end());
      return plot_dir(plot_target, plot_args);
    }
    if (*check) {
      std::cout << check_scene(opt) << "\n";
      return 0;
    }
    // `meniscus` alone or `meniscus run` with no scene: the quick-start scene.
    if (opt.scene.empty() && opt.restart.empty()) opt.scene = default_scene_path();
    opt.progress = !no_progress;
    return run_scene(opt);
  } catch (const InputError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "internal error: {}\n", e.what());
    return 1;
  }
}
