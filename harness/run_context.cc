#include "run_context.h"

#include <unistd.h>

#include <H5public.h>
#include <fmt/format.h>
#include <sqlite3.h>

#include <ctime>
#include <thread>

#include "plugin_loader.h"
#include "shell.h"

#ifndef EQUIVBENCH_SOURCE_DIR
#define EQUIVBENCH_SOURCE_DIR ""
#endif
#ifndef EQUIVBENCH_VERSION
#define EQUIVBENCH_VERSION "0.0.0"
#endif

using nlohmann::json;

namespace equivbench {

json run_context(const Study& study, const PluginRegistry& registry, const std::string& command_line) {
  std::string src = EQUIVBENCH_SOURCE_DIR;
  const std::string git = "git -C " + shell_quote(src);
  std::string rev = src.empty() ? "" : run_captured(git + " rev-parse HEAD 2>/dev/null");
  if (!rev.empty() && !run_captured(git + " status --porcelain --untracked-files=no 2>/dev/null").empty())
    rev += "-dirty";
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  char date[32];
  std::time_t t = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  unsigned h5maj = 0, h5min = 0, h5rel = 0;
  H5get_libversion(&h5maj, &h5min, &h5rel);
  json plugins = json::array();
  for (const auto& p : registry.plugins())
    plugins.push_back({{"kind", kind_name(p.descriptor->kind)},
                       {"name", p.descriptor->name},
                       {"version", p.descriptor->version},
                       {"libraries", p.descriptor->libraries},
                       {"path", p.path}});
  return {{"schema_version", 1},
          {"harness_version", EQUIVBENCH_VERSION},
          {"abi_version", EQUIVBENCH_ABI_VERSION},
          {"git_revision", rev.empty() ? "unknown" : rev},
          {"host", host},
          {"cores", static_cast<int>(std::thread::hardware_concurrency())},
          {"date", date},
          {"command", command_line},
          {"study", study.name},
          {"study_file", study.file},
          {"profile", profile_name(study.profile)},
          {"backend", study.backend},
          {"libraries",
           {{"sqlite", sqlite3_libversion()},
            {"hdf5", fmt::format("{}.{}.{}", h5maj, h5min, h5rel)},
            {"fmt", std::to_string(FMT_VERSION)},
            {"nlohmann_json", fmt::format("{}.{}.{}", NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
                                          NLOHMANN_JSON_VERSION_PATCH)}}},
          {"plugins", plugins}};
}

}  // namespace equivbench
