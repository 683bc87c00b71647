// The study commands: plugins, plan, run, report, compare, merge, submit.
#include <unistd.h>

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include "cli.h"
#include "cluster.h"
#include "compare.h"
#include "equivbench/params.h"
#include "estimate.h"
#include "exit_status.h"
#include "machine_share.h"
#include "plan.h"
#include "report.h"
#include "runner.h"
#include "store.h"
#include "strata.h"
#include "study.h"

namespace fs = std::filesystem;

namespace equivbench {
namespace {

// diff's convention, so that CI can tell a behavioural change from a broken input
int cmd_compare(const std::string& a, const std::string& b, double alpha, double tolerance,
                const std::vector<std::string>& matches, const std::string& json_out) try {
  if (!(alpha > 0 && alpha < 1)) throw std::runtime_error("--alpha must lie in (0, 1)");
  if (!(tolerance >= 0 && tolerance < 1)) throw std::runtime_error("--tolerance must lie in [0, 1)");
  const std::string pa = find_results_store(a), pb = find_results_store(b);
  const ResultsStore sa(pa), sb(pb);
  std::map<std::string, std::string> same_method;
  for (const auto& m : matches) {
    const auto eq = m.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == m.size())
      throw std::runtime_error("--match " + m + ": expected METHOD_IN_A=METHOD_IN_B");
    same_method[m.substr(0, eq)] = m.substr(eq + 1);
  }
  const Comparison c = compare_stores(sa, sb, alpha, tolerance, same_method);
  std::cout << comparison_text(c);
  if (!json_out.empty()) {
    std::ofstream out(json_out);
    if (!(out << comparison_json(c).dump(1) << "\n")) throw std::runtime_error(json_out + ": cannot write");
  }
  if (c.cells.empty()) throw std::runtime_error("the two stores share no evaluation cell with scored episodes");
  return c.significant() ? kCompareDiffers : kCompareSame;
} catch (const std::exception& e) {
  std::cerr << "error: " << e.what() << "\n";
  return kCompareTrouble;
}

int cmd_strata(const std::string& results, const std::string& by, const std::vector<double>& cuts,
               const std::string& task, const std::string& method, const std::string& json_out) {
  const ResultsStore store(find_results_store(results));
  const Strata s = strata_of(store, by, cuts, task, method);
  std::cout << strata_text(s);
  if (!json_out.empty()) {
    std::ofstream out(json_out);
    if (!(out << strata_json(s).dump(1) << "\n")) throw std::runtime_error(json_out + ": cannot write");
  }
  if (s.rows.empty()) throw std::runtime_error(results + ": no scored evaluation episode records the scene's " + by);
  return 0;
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
      std::cout << fmt::format("  {} {}  [{}]\n    {}\n    {}\n", d.name, d.version, joined(d.capabilities), d.doc,
                               p.path);
      if (kind == PluginKind::task)
        std::cout << fmt::format("    evaluation setups: {}; needs a backend with: {}\n", joined(d.task.setups),
                                 joined(d.capabilities));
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
            std::cout << fmt::format("      {} ({}, default {}): {}\n", s.key, param_type_name(s.type), s.default_value,
                                     s.doc);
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

struct EstimateArgs {
  bool estimate = false, fresh = false;
  int jobs = 0;
  std::string json;
};

// The predicted cost of what is left to run, measured on a miniature of the study (estimate.h).
int cmd_estimate(const Study& study, const Plan& plan, const PluginRegistry& reg, const RunPaths& paths,
                 const EstimateArgs& ea) {
  EstimateOptions eo;
  eo.jobs = ea.jobs > 0 ? ea.jobs : machine_cores();
  eo.probe_root = (fs::path(paths.run_dir) / "estimate").string();
  eo.progress_tty = isatty(STDOUT_FILENO);
  if (ea.fresh) fs::remove_all(eo.probe_root);
  install_stop_handlers();
  std::cout << fmt::format("measuring a miniature of study {} in {} ({} cells at once)\n", study.name, eo.probe_root,
                           eo.jobs);
  const StudyEstimate e = estimate_study(study, plan, reg, paths, eo);
  const int cores = machine_cores();
  std::cout << "\n" << estimate_text(study, e, cores);
  if (!ea.json.empty()) {
    std::ofstream out(ea.json);
    if (!(out << estimate_json(study, e, cores).dump(1) << "\n")) throw std::runtime_error(ea.json + ": cannot write");
  }
  return e.probe_cells_failed ? kExitCellsFailed : kExitOk;
}

int cmd_plan(const StudyArgs& a, const EstimateArgs& ea) {
  PluginRegistry reg;
  reg.scan_default();
  Study study = load_or_explain(a, reg);
  Plan plan = make_plan(study, reg);
  RunPaths paths = run_paths(study, a.results);
  if (ea.estimate) return cmd_estimate(study, plan, reg, paths, ea);
  std::unique_ptr<ResultsStore> store;
  if (fs::exists(paths.store)) store = std::make_unique<ResultsStore>(paths.store);
  std::cout << fmt::format("study {} ({}), profile {}, backend {}: {} cells\n", study.name, study.file,
                           profile_name(study.profile), study.backend, plan.cells.size());
  std::map<std::string, int> counts;
  for (const auto& c : plan.cells) {
    std::string state = "pending";
    if (store)
      state = cell_state(c, *store, paths);
    else if (fs::exists(cell_dir(paths, c) / "done.json"))
      state = "cached";
    ++counts[state];
    std::cout << fmt::format("  {}  {:<8} {:<56} {}\n", c.spec.key, stage_name(c.spec.stage), c.label(), state);
  }
  std::cout << "summary:";
  for (const auto& [s, n] : counts) std::cout << " " << n << " " << s;
  std::cout << "\n";
  return 0;
}

int cmd_report(const StudyArgs& a, const std::string& out_dir, bool videos, std::vector<std::string>* written) {
  PluginRegistry reg;
  reg.scan_default();
  Study study = load_or_explain(a, reg);
  RunPaths paths = run_paths(study, a.results);
  if (!fs::exists(paths.store)) throw std::runtime_error(paths.store + ": no results store (run the study first)");
  ResultsStore store(paths.store);
  const Plan plan = make_plan(study, reg);
  // without paths the report finds no videos: a copy to commit or mail without the gallery
  *written = write_report(study, collect_report(study, store, videos ? &paths : nullptr, &plan),
                          out_dir.empty() ? paths.report : out_dir);
  return 0;
}

void print_report_paths(const RunPaths& paths) {
  std::cout << "report: " << (fs::path(paths.report) / "report.html").string() << "\n";
  std::cout << "        " << (fs::path(paths.report) / "report.md").string() << "\n";
}

// Exit status (exit_status.h): done, cells failed, cells waiting, or interrupted.
int cmd_run(const StudyArgs& a, RunOptions opt) {
  PluginRegistry reg;
  reg.scan_default();
  Study study = load_or_explain(a, reg);
  Plan plan = make_plan(study, reg);
  RunPaths paths = run_paths(study, a.results);
  // a shard writes its own store (shared file systems and concurrent SQLite writers do not mix)
  const std::string store_path = opt.shard ? shard_store_path(paths, opt.stage, *opt.shard) : paths.store;
  fs::create_directories(fs::path(store_path).parent_path());
  ResultsStore store(store_path);
  opt.results_root = a.results;
  install_stop_handlers();
  std::cout << fmt::format("study {}: {} cells (data {}, pretrain {}, train {}, eval {}), results in {}\n", study.name,
                           plan.cells.size(), plan.count(Stage::data), plan.count(Stage::pretrain),
                           plan.count(Stage::train), plan.count(Stage::eval), paths.run_dir);
  // registered for as long as the run lasts, so that a run started beside it can warn too; a registry that
  // cannot be written costs the warning, not the run
  std::unique_ptr<RunRegistration> registration;
  const int threads = thread_budget(opt).total();
  try {
    registration = std::make_unique<RunRegistration>(default_run_registry(), threads, study.name);
    const int cores = machine_cores();
    if (auto warning = oversubscription_warning(registration->others(), threads, cores)) std::cerr << *warning << "\n";
  } catch (const std::exception& e) {
    std::cerr << "note: " << e.what() << " (runs beside this one will not be told of it)\n";
  }
  RunSummary s = run_plan(study, plan, reg, store, opt);
  if (s.interrupted) {
    std::cout << "stopped; nothing finished was lost. Resume with the same command.\n";
    return kExitInterrupted;
  }
  if (!s.out_of_space.empty()) {
    std::cerr << "error: no space left on device: " << s.out_of_space
              << "\nstopped; nothing finished was lost, and the cells stopped are not recorded as failed. Free space "
                 "and run the same command again.\n";
    return kExitError;
  }
  std::cout << fmt::format("{} cells ran, {} imported from the cache, {} already done, {} failed\n",
                           s.done - s.imported, s.imported, s.skipped_cached, s.failed);
  if (opt.shard) {
    std::cout << "shard store: " << store_path << "\nfold the shards with: equivbench merge " << a.file << "\n";
  } else {
    write_report(study, collect_report(study, store, &paths, &plan), paths.report);
    print_report_paths(paths);
  }
  if (s.waiting) {
    std::cout << s.waiting << " cells wait on inputs of another stage or shard: run those first\n";
    return kExitCellsWaiting;
  }
  return s.failed ? kExitCellsFailed : kExitOk;
}

int cmd_merge(const StudyArgs& a, const std::string& command_line) {
  PluginRegistry reg;
  reg.scan_default();
  Study study = load_or_explain(a, reg);
  RunPaths paths = run_paths(study, a.results);
  fs::create_directories(paths.run_dir);
  ResultsStore store(paths.store);
  const long long run_id = store.begin_run(run_context(study, reg, command_line));
  MergeSummary m = merge_shards(paths, store, run_id);
  store.end_run(run_id, "merged " + std::to_string(m.shard_files.size()) + " shard stores");
  std::cout << fmt::format("merged {} cell rows from {} shard stores into {}", m.cells, m.shard_files.size(),
                           paths.store);
  if (m.kept_done) std::cout << fmt::format(" ({} failed rows not taken: the store has them done)", m.kept_done);
  std::cout << "\n";
  const Plan plan = make_plan(study, reg);
  write_report(study, collect_report(study, store, &paths, &plan), paths.report);
  print_report_paths(paths);
  return 0;
}

int cmd_submit(const StudyArgs& a, bool slurm, const SlurmOptions& o) {
  if (!slurm)
    throw std::invalid_argument(
        "submit needs a scheduler: --slurm (any other scheduler can run `run --stage S --shard i/N`)");
  PluginRegistry reg;
  reg.scan_default();
  Study study = load_or_explain(a, reg);
  Plan plan = make_plan(study, reg);
  RunPaths paths = run_paths(study, a.results);
  std::vector<std::string> run_args = {"--results", fs::absolute(a.results).string()};
  if (!a.profile.empty()) run_args.insert(run_args.end(), {"--profile", a.profile});
  if (!a.backend.empty()) run_args.insert(run_args.end(), {"--backend", a.backend});
  const auto jobs = submit_slurm(study, plan, paths, a.file, run_args, o);
  for (const auto& j : jobs) {
    std::string what = j.array_size ? fmt::format("{} array tasks", j.array_size) : "fold and report";
    std::cout << fmt::format("{:<9} {:<40} {}{}\n", j.stage, j.script, what,
                             j.job_id.empty() ? "" : "  job " + j.job_id);
  }
  if (o.dry_run)
    std::cout << "dry run: nothing submitted; submit in this order, each after the previous one succeeds\n";
  else
    std::cout << "watch with: squeue -u $USER; the report is written by the merge job to " << paths.report << "\n";
  return 0;
}

}  // namespace

void add_study_commands(CLI::App& app, CommandRun* chosen, const std::string& command_line) {
  struct Options {
    bool verbose = false, plain = false, slurm = false, no_videos = false;
    StudyArgs sa;
    RunOptions ro;
    std::string out_dir;
    SlurmOptions so;
  };
  auto o = std::make_shared<Options>();  // owned by the callbacks, so it lives as long as `app`
  bool &verbose = o->verbose, &plain = o->plain, &slurm = o->slurm;
  StudyArgs& sa = o->sa;
  RunOptions& ro = o->ro;
  std::string& out_dir = o->out_dir;
  SlurmOptions& so = o->so;
  auto* plugins = app.add_subcommand("plugins", "list every plugin on the plugin path, and the refused ones");
  plugins->add_flag("-v,--verbose", verbose, "also list recipe parameters");

  auto add_study = [&sa](CLI::App* sub) {
    sub->add_option("study", sa.file, "study file (YAML)")->required()->check(CLI::ExistingFile);
    sub->add_option("--backend", sa.backend, "run on another backend plugin");
    sub->add_option("--profile", sa.profile, "smoke, quick or paper");
    sub->add_option("--results", sa.results, "results root (cache/ and one folder per study)");
  };
  auto* plan = app.add_subcommand("plan", "print the matrix: every cell, its key, stage and state");
  add_study(plan);
  auto ea = std::make_shared<EstimateArgs>();
  plan->add_flag("--estimate", ea->estimate,
                 "instead, predict the core-hours per stage of what is left to run, from a miniature of the study "
                 "run here (cached in <study folder>/estimate)");
  plan->add_flag("--fresh", ea->fresh, "with --estimate: measure the miniature again instead of reusing its cache");
  plan->add_option("--json", ea->json, "with --estimate: also write the estimate as JSON to this file");
  plan->add_option("-j,--jobs", ea->jobs, "with --estimate: miniature cells at once (default: number of cores)");

  ro.command_line = command_line;
  auto* run = app.add_subcommand("run", "run what is not done, then write the report");
  add_study(run);
  run->add_option("-j,--jobs", ro.jobs, "cells at once (default: number of cores)");
  run->add_option("--threads", ro.threads, "total thread budget split between cells (default: cores)");
  run->add_flag("--retry-failed", ro.retry_failed, "run failed cells again");
  // --stage and --shard are checked here, at the edge, and reach the runner typed
  run->add_option_function<std::string>(
      "--stage",
      [&ro](const std::string& text) {
        Stage s;
        if (!parse_stage(text, &s))
          throw CLI::ValidationError("--stage '" + text + "': expected data, pretrain, train or eval");
        ro.stage = s;
      },
      "run only this stage's cells: data, pretrain, train or eval");
  run->add_option_function<std::string>(
      "--shard",
      [&ro](const std::string& text) {
        try {
          ro.shard = parse_shard(text);
        } catch (const std::invalid_argument& e) {
          throw CLI::ValidationError(e.what());
        }
      },
      "i/N: run only every N-th cell (of --stage), into its own store (for schedulers)");
  run->add_flag("--plain", plain, "plain progress lines even on a terminal");

  auto* report =
      app.add_subcommand("report", "write report.md, report.html, SVG figures, results.json and results.csv");
  add_study(report);
  report->add_option("--out", out_dir, "output directory (default: <results>/<study>/report)");
  report->add_flag("--no-videos", o->no_videos, "leave the rollout videos out (a report to commit or mail)");

  struct CompareArgs {
    std::string a, b, json;
    std::vector<std::string> matches;
    double alpha = 0.05, tolerance = 0.01;
  };
  auto ca = std::make_shared<CompareArgs>();
  auto* compare = app.add_subcommand(
      "compare",
      "which evaluation cells of two results stores differ beyond noise (paired bootstrap, Holm); exit 0 none, "
      "1 some, 2 trouble");
  compare->add_option("a", ca->a, "results folder of a study (or its results.sqlite): the baseline")->required();
  compare->add_option("b", ca->b, "the run compared with it")->required();
  compare->add_option("--alpha", ca->alpha, "family-wise error rate (default 0.05)");
  compare->add_option("--tolerance", ca->tolerance,
                      "reward differences up to this size are not counted, however certain (default 0.01)");
  compare->add_option("--match", ca->matches,
                      "A_METHOD=B_METHOD: compare B's method as A's (two variants in two studies); repeatable");
  compare->add_option("--json", ca->json, "also write the comparison as JSON to this file");
  compare->callback([ca, chosen] {
    *chosen = [ca] { return cmd_compare(ca->a, ca->b, ca->alpha, ca->tolerance, ca->matches, ca->json); };
  });

  struct StrataArgs {
    std::string results, by, task, method, json;
    std::vector<double> cuts;
  };
  auto st = std::make_shared<StrataArgs>();
  auto* strata = app.add_subcommand(
      "strata",
      "a results store's evaluation rewards split by a property of the scene (a scene value, a ratio or an angle)");
  strata->add_option("results", st->results, "results folder of a study (or its results.sqlite)")->required();
  strata
      ->add_option("--by", st->by,
                   "a scene value the task records, KEY/KEY for their ratio (e.g. scale_cloth_y/scale_cloth_x), or "
                   "angle:KEY for an angle's distance from 0 in degrees (e.g. angle:psi, how far a scene is turned; "
                   "the report's episodes.csv lists the values as scene_*)")
      ->required();
  strata->add_option("--cuts", st->cuts, "ascending cut points, comma-separated (e.g. 0.909,1.1)")
      ->required()
      ->delimiter(',');
  strata->add_option("--task", st->task, "only this task");
  strata->add_option("--method", st->method, "only this method");
  strata->add_option("--json", st->json, "also write the strata as JSON to this file");
  strata->callback([st, chosen] {
    *chosen = [st] { return cmd_strata(st->results, st->by, st->cuts, st->task, st->method, st->json); };
  });

  auto* merge =
      app.add_subcommand("merge", "fold the shard stores of a sharded run into the study's store, then report");
  add_study(merge);

  auto* submit = app.add_subcommand("submit", "write and submit one Slurm job array per stage, then a merge job");
  add_study(submit);
  submit->add_flag("--slurm", slurm, "submit to Slurm (the supported cluster engine)");
  submit->add_option("--shards", so.shards, "array tasks per stage at most (default 4)");
  submit->add_option("--cpus-per-task", so.cpus_per_task, "cells each array task runs at once (default 2)");
  submit->add_option("--partition", so.partition, "Slurm partition");
  submit->add_option("--account", so.account, "Slurm account");
  submit->add_option("--time", so.time_limit, "Slurm time limit per array task, e.g. 04:00:00");
  submit->add_option("--mem", so.memory, "Slurm memory per array task, e.g. 8G");
  submit->add_option("--sbatch", so.extra, "another #SBATCH option, verbatim (repeatable)");
  submit->add_flag("--dry-run", so.dry_run, "write the job scripts and print them; submit nothing");

  plugins->callback([o, chosen] { *chosen = [o] { return cmd_plugins(o->verbose); }; });
  plan->callback([o, ea, chosen] { *chosen = [o, ea] { return cmd_plan(o->sa, *ea); }; });
  run->callback([o, chosen] {
    *chosen = [o] {
      o->ro.progress_tty = !o->plain && isatty(STDOUT_FILENO);
      return cmd_run(o->sa, o->ro);
    };
  });
  merge->callback(
      [o, chosen, command_line] { *chosen = [o, command_line] { return cmd_merge(o->sa, command_line); }; });
  submit->callback([o, chosen] { *chosen = [o] { return cmd_submit(o->sa, o->slurm, o->so); }; });
  report->callback([o, chosen] {
    *chosen = [o] {
      std::vector<std::string> written;
      const int rc = cmd_report(o->sa, o->out_dir, !o->no_videos, &written);
      for (const auto& w : written) std::cout << w << "\n";
      return rc;
    };
  });
}

}  // namespace equivbench
