#include "cluster.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "atomic_file.h"
#include "exit_status.h"
#include "shell.h"

namespace fs = std::filesystem;

namespace equivbench {

MergeSummary merge_shards(const RunPaths& paths, ResultsStore& into, long long run_id) {
  MergeSummary summary;
  const fs::path dir = fs::path(paths.run_dir) / "shards";
  if (fs::is_directory(dir))
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.path().extension() == ".sqlite") summary.shard_files.push_back(entry.path().string());
  if (summary.shard_files.empty())
    throw std::runtime_error(dir.string() + ": no shard stores to merge (they come from `run --shard i/N`)");
  std::sort(summary.shard_files.begin(), summary.shard_files.end());
  for (const std::string& file : summary.shard_files) {
    if (fs::file_size(file) == 0) throw std::runtime_error(file + ": empty shard store (its job never started?)");
    ResultsStore shard(file);
    for (CellRow cell : shard.cells()) {
      const auto existing = into.cell(cell.key);
      if (cell.status == "failed" && existing && existing->status == "done") {
        ++summary.kept_done;  // a later retry succeeded: keep it
        continue;
      }
      cell.run_id = run_id;
      into.commit_cell(cell, shard.episodes(cell.key));
      ++summary.cells;
    }
  }
  return summary;
}

namespace {

std::string joined(const std::vector<std::string>& args) {
  std::string out;
  for (const auto& a : args) {
    out += ' ';
    out += shell_quote(a);
  }
  return out;
}

std::string header(const std::string& name, const fs::path& log, const SlurmOptions& o, int cpus) {
  std::string h = "#!/bin/bash\n";
  h +=
      fmt::format("#SBATCH --job-name={}\n#SBATCH --output={}\n#SBATCH --cpus-per-task={}\n", name, log.string(), cpus);
  // a preempted or failed-node task is queued again and resumes its shard (a run resumes where it
  // stopped); its log keeps both attempts
  h += "#SBATCH --requeue\n#SBATCH --open-mode=append\n";
  if (!o.partition.empty()) h += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.account.empty()) h += "#SBATCH --account=" + o.account + "\n";
  if (!o.time_limit.empty()) h += "#SBATCH --time=" + o.time_limit + "\n";
  if (!o.memory.empty()) h += "#SBATCH --mem=" + o.memory + "\n";
  for (const auto& e : o.extra) h += "#SBATCH " + e + "\n";
  return h;
}

// Runs sbatch and returns the job id it prints with --parsable ("id" or "id;cluster").
std::string sbatch(const std::string& script, const std::string& dependency) {
  std::string cmd = "sbatch --parsable";
  if (!dependency.empty()) cmd += " --dependency=" + dependency;
  int status = 0;
  const std::string out = run_captured(cmd + " " + shell_quote(script) + " 2>&1", &status);
  if (status != 0 || out.empty() || !std::isdigit(static_cast<unsigned char>(out[0])))
    throw std::runtime_error(script + ": sbatch failed: " + (out.empty() ? "no output" : out));
  return out.substr(0, out.find(';'));
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  size_t start = 0;
  while (start <= dirs.size()) {
    const size_t end = std::min(dirs.find(':', start), dirs.size());
    if (access((fs::path(dirs.substr(start, end - start)) / program).c_str(), X_OK) == 0) return true;
    start = end + 1;
  }
  return false;
}

}  // namespace

std::vector<SlurmJob> submit_slurm(const Study& study, const Plan& plan, const RunPaths& paths,
                                   const std::string& study_file, const std::vector<std::string>& run_args,
                                   const SlurmOptions& o) {
  if (o.shards < 1 || o.cpus_per_task < 1)
    throw std::invalid_argument("--shards and --cpus-per-task must be at least 1");
  if (!o.dry_run && !on_path("sbatch"))
    throw std::runtime_error(
        "sbatch is not on PATH: submit from a Slurm login node, or write the scripts only with --dry-run");
  std::error_code ec;
  const std::string exe = fs::read_symlink("/proc/self/exe", ec).string();
  const std::string study_abs = fs::absolute(study_file).string();
  const fs::path dir = fs::path(paths.run_dir) / "slurm";
  fs::create_directories(dir / "logs");
  std::unique_ptr<ResultsStore> store;
  if (fs::exists(paths.store)) store = std::make_unique<ResultsStore>(paths.store);

  std::vector<SlurmJob> jobs;
  for (Stage s : {Stage::data, Stage::pretrain, Stage::train, Stage::eval}) {
    int total = 0, pending = 0;
    for (const Cell& c : plan.cells)
      if (c.spec.stage == s) {
        ++total;
        pending += !store || cell_state(c, *store, paths) != "done";
      }
    if (pending == 0) continue;  // nothing to do in this stage
    SlurmJob job;
    job.stage = stage_name(s);
    job.array_size = std::min(o.shards, total);
    job.script = (dir / (job.stage + ".sbatch")).string();
    std::string text = header("equivbench-" + study.name + "-" + job.stage, dir / "logs" / (job.stage + "-%A_%a.out"),
                              o, o.cpus_per_task);
    text += fmt::format("#SBATCH --array=0-{}\n", job.array_size - 1);
    text += fmt::format(
        "# written by `equivbench submit`: shard $SLURM_ARRAY_TASK_ID of {} of the {} stage of study {};\n"
        "# each shard writes its own store under {}/shards, folded by the merge job.\n",
        job.array_size, job.stage, study.name, paths.run_dir);
    text += "cd " + shell_quote(fs::current_path().string()) + "\n";
    text += shell_quote(exe) + " run " + shell_quote(study_abs) + joined(run_args) + " --stage " + job.stage +
            " --shard \"${SLURM_ARRAY_TASK_ID}/" + std::to_string(job.array_size) + "\"" +
            fmt::format(" -j {} --threads {} --plain\n", o.cpus_per_task, o.cpus_per_task);
    text += fmt::format(
        "status=$?\n"
        "# {0}: some cells failed; they are recorded (NULL rows, reasons) and the next stage still runs\n"
        "# (an invalid study, {1}, or an error stops the chain)\n"
        "if [ \"$status\" -eq {0} ]; then exit 0; fi\n"
        "exit \"$status\"\n",
        static_cast<int>(kExitCellsFailed), static_cast<int>(kExitInvalidStudy));
    write_file_atomic(job.script, text);
    fs::permissions(job.script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
    jobs.push_back(job);
  }
  SlurmJob merge;
  merge.stage = "merge";
  merge.script = (dir / "merge.sbatch").string();
  std::string text = header("equivbench-" + study.name + "-merge", dir / "logs" / "merge-%j.out", o, 1);
  text += "# written by `equivbench submit`: folds the shard stores into the study's store and writes the report\n";
  text += "cd " + shell_quote(fs::current_path().string()) + "\n";
  text += "exec " + shell_quote(exe) + " merge " + shell_quote(study_abs) + joined(run_args) + "\n";
  write_file_atomic(merge.script, text);
  fs::permissions(merge.script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  jobs.push_back(merge);

  if (o.dry_run) return jobs;
  std::string previous;
  for (SlurmJob& job : jobs) {
    const bool is_merge = job.stage == "merge";
    job.job_id = sbatch(job.script, previous.empty() ? "" : (is_merge ? "afterany:" : "afterok:") + previous);
    previous = job.job_id;
  }
  return jobs;
}

}  // namespace equivbench
