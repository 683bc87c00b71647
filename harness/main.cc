// equivbench: the command line (docs/cli.md).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "cell_exec.h"
#include "equivbench/params.h"
#include "plan.h"
#include "plugin_loader.h"
#include "report.h"
#include "runner.h"
#include "store.h"
#include "study.h"

namespace fs = std::filesystem;
using namespace equivbench;

namespace {

std::string joined(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

int cmd_plugins(bool verbose) {
  PluginRegistry reg;
  reg.scan_default();
  std::cout << "plugin path:\n";
  for (const auto& d : reg.searched()) std::cout << "  " << d << (fs::is_directory(d) ? "" : "  (missing)") << "\n";
  for (PluginKind kind : {PluginKind::backend, PluginKind::task, PluginKind::policy}) {
    std::cout << "\n" << kind_name(kind) << " plugins:\n";
    for (const auto& p : reg.plugins()) {
      const auto& d = *p.descriptor;
      if (d.kind != kind) continue;
      std::cout << fmt::format("  {} {}  [{}]\n    {}\n    {}\n", d.name, d.version, joined(d.capabilities), d.doc, p.path);
      if (!d.params.empty()) {
        std::cout << "    configuration keys:\n";
        for (const auto& s : d.params)
          std::cout << fmt::format("      {} ({}{}{}): {}\n", s.key, param_type_name(s.type),
                                   s.default_value.empty() ? "" : ", default ", s.default_value, s.doc);
      }
      for (const auto& r : d.recipes) {
        std::cout << fmt::format("    pre-training recipe {}: {}\n", r.name, r.doc);
        if (verbose)
          for (const auto& s : r.params)
            std::cout << fmt::format("      {} ({}, default {}): {}\n", s.key, param_type_name(s.type), s.default_value, s.doc);
      }
    }
  }
  if (!reg.refused().empty()) {
    std::cout << "\nrefused:\n";
    for (const auto& r : reg.refused()) std::cout << "  " << r.reason << "\n";
  }
  return 0;
}

struct StudyArgs {
  std::string file, backend, profile, results = "results";
};

Study load_or_explain(const StudyArgs& a, const PluginRegistry& reg) {
  return load_study(a.file, &reg, a.backend, a.profile);
}

int cmd_plan(const StudyArgs& a) {
  PluginRegistry reg;
  reg.scan_default();
  Study study = load_or_explain(a, reg);
  Plan plan = make_plan(study, reg);
  RunPaths paths = run_paths(study, a.results);
  std::unique_ptr<ResultsStore> store;
  if (fs::exists(paths.store)) store = std::make_unique<ResultsStore>(paths.store);
  std::cout << fmt::format("study {} ({}), profile {}, backend {}: {} cells\n", study.name, study.file,
                           profile_name(study.profile), study.backend, plan.cells.size());
  std::map<std::string, int> counts;
  for (const auto& c : plan.cells) {
    std::string state = "pending";
    if (store) state = cell_state(c, *store, paths);
    else if (fs::exists(fs::path(paths.cache) / stage_name(c.stage) / c.key / "done.json")) state = "cached";
    ++counts[state];
    std::cout << fmt::format("  {}  {:<8} {:<56} {}\n", c.key, stage_name(c.stage), c.label(), state);
  }
  std::cout << "summary:";
  for (const auto& [s, n] : counts) std::cout << " " << n << " " << s;
  std::cout << "\n";
  return 0;
}

int cmd_report(const StudyArgs& a, const std::string& out_dir, std::vector<std::string>* written) {
  PluginRegistry reg;
  reg.scan_default();
  Study study = load_or_explain(a, reg);
  RunPaths paths = run_paths(study, a.results);
  if (!fs::exists(paths.store)) throw std::runtime_error(paths.store + ": no results store (run the study first)");
  ResultsStore store(paths.store);
  *written = write_report(study, collect_report(study, store), out_dir.empty() ? paths.report : out_dir);
  return 0;
}

int cmd_run(const StudyArgs& a, RunOptions opt) {
  PluginRegistry reg;
  reg.scan_default();
  Study study = load_or_explain(a, reg);
  Plan plan = make_plan(study, reg);
  RunPaths paths = run_paths(study, a.results);
  fs::create_directories(paths.run_dir);
  ResultsStore store(paths.store);
  opt.results_root = a.results;
  install_stop_handlers();
  std::cout << fmt::format("study {}: {} cells (data {}, pretrain {}, train {}, eval {}), results in {}\n", study.name,
                           plan.cells.size(), plan.count(Stage::data), plan.count(Stage::pretrain),
                           plan.count(Stage::train), plan.count(Stage::eval), paths.run_dir);
  RunSummary s = run_plan(study, plan, reg, store, opt);
  if (s.interrupted) {
    std::cout << "stopped; nothing finished was lost. Resume with the same command.\n";
    return 130;
  }
  auto written = write_report(study, collect_report(study, store), paths.report);
  std::cout << fmt::format("{} cells ran, {} imported from the cache, {} already done, {} failed\n", s.done - s.imported,
                           s.imported, s.skipped_cached, s.failed);
  std::cout << "report: " << (fs::path(paths.report) / "report.html").string() << "\n";
  std::cout << "        " << (fs::path(paths.report) / "report.md").string() << "\n";
  return s.failed ? 2 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"EquivBench: the EquivAct comparison matrix as a benchmark harness"};
  app.require_subcommand(1);
  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);

  bool verbose = false;
  auto* plugins = app.add_subcommand("plugins", "list every plugin on the plugin path, and the refused ones");
  plugins->add_flag("-v,--verbose", verbose, "also list recipe parameters");

  StudyArgs sa;
  auto add_study = [&sa](CLI::App* sub) {
    sub->add_option("study", sa.file, "study file (YAML)")->required()->check(CLI::ExistingFile);
    sub->add_option("--backend", sa.backend, "run on another backend plugin");
    sub->add_option("--profile", sa.profile, "smoke, quick or paper");
    sub->add_option("--results", sa.results, "results root (cache/ and one folder per study)");
  };
  auto* plan = app.add_subcommand("plan", "print the matrix: every cell, its key, stage and state");
  add_study(plan);

  RunOptions ro;
  ro.command_line = command_line;
  auto* run = app.add_subcommand("run", "run what is not done, then write the report");
  add_study(run);
  run->add_option("-j,--jobs", ro.jobs, "cells at once (default: number of cores)");
  run->add_option("--threads", ro.threads, "total thread budget split between cells (default: cores)");
  run->add_flag("--retry-failed", ro.retry_failed, "run failed cells again");
  run->add_option("--shard", ro.shard, "i/N: run only this shard's cells (for schedulers)");
  bool plain = false;
  run->add_flag("--plain", plain, "plain progress lines even on a terminal");

  std::string out_dir;
  auto* report = app.add_subcommand("report", "write report.md, report.html, SVG figures, results.json and results.csv");
  add_study(report);
  report->add_option("--out", out_dir, "output directory (default: <results>/<study>/report)");

  std::string spec;
  auto* exec = app.add_subcommand("exec-cell", "run one cell (the runner's child process)");
  exec->group("");  // internal
  exec->add_option("spec", spec)->required();

  CLI11_PARSE(app, argc, argv);
  try {
    if (*plugins) return cmd_plugins(verbose);
    if (*plan) return cmd_plan(sa);
    if (*run) {
      ro.progress_tty = !plain && isatty(STDOUT_FILENO);
      return cmd_run(sa, ro);
    }
    if (*report) {
      std::vector<std::string> written;
      int rc = cmd_report(sa, out_dir, &written);
      for (const auto& w : written) std::cout << w << "\n";
      return rc;
    }
    if (*exec) return exec_cell(spec);
  } catch (const StudyError& e) {
    std::cerr << "error: " << e.what() << "\nnothing was run.\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
