// The loader refuses what is not a plugin of this ABI, with a message naming the file and the reason.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "plugin_loader.h"

namespace fs = std::filesystem;
using namespace equivbench;

namespace {

std::string refusal(const std::string& file) {
  LoadedPlugin p;
  std::string why;
  EXPECT_FALSE(load_plugin_file(file, &p, &why)) << file;
  return why;
}

TEST(PluginLoader, RefusesAnotherAbiVersionNamingFileAndBothVersions) {
  const std::string file = std::string(BAD_PLUGIN_DIR) + "/old_abi.so";
  const std::string why = refusal(file);
  EXPECT_NE(why.find(file), std::string::npos) << why;
  EXPECT_NE(why.find("ABI version 999"), std::string::npos) << why;
  EXPECT_NE(why.find("ABI version " + std::to_string(EQUIVBENCH_ABI_VERSION)), std::string::npos) << why;
}

TEST(PluginLoader, RefusesASharedLibraryWithoutEntryPoint) {
  const std::string file = std::string(BAD_PLUGIN_DIR) + "/not_a_plugin.so";
  const std::string why = refusal(file);
  EXPECT_NE(why.find(file), std::string::npos) << why;
  EXPECT_NE(why.find("not an EquivBench plugin"), std::string::npos) << why;
}

TEST(PluginLoader, ReportsTheDynamicLinkerErrorForAnUnresolvedSymbol) {
  const std::string file = std::string(BAD_PLUGIN_DIR) + "/unresolved_symbol.so";
  const std::string why = refusal(file);
  EXPECT_NE(why.find(file), std::string::npos) << why;
  EXPECT_NE(why.find("equivbench_symbol_that_does_not_exist"), std::string::npos) << why;  // dlerror text
}

TEST(PluginLoader, RefusesAFileThatIsNotAnElfObject) {
  const fs::path dir = fs::temp_directory_path() / ("eb_loader_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string file = (dir / "garbage.so").string();
  std::ofstream(file) << "this is text, not a shared object\n";
  const std::string why = refusal(file);
  EXPECT_NE(why.find(file), std::string::npos) << why;
  EXPECT_NE(why.find("cannot load"), std::string::npos) << why;
  fs::remove_all(dir);
}

TEST(PluginLoader, RegistryListsGoodPluginsAndRecordsRefusals) {
  PluginRegistry reg;
  reg.scan({FIXTURE_PLUGIN_DIR, BAD_PLUGIN_DIR, "/nonexistent/dir"});
  ASSERT_NE(reg.find(PluginKind::backend, "fixture_points"), nullptr);
  ASSERT_NE(reg.find(PluginKind::task, "fixture_reach"), nullptr);
  ASSERT_NE(reg.find(PluginKind::policy, "fixture_faulty"), nullptr);
  EXPECT_EQ(reg.find(PluginKind::policy, "fixture_points"), nullptr);  // kinds are separate
  EXPECT_EQ(reg.refused().size(), 3u);
  const auto* d = reg.find(PluginKind::backend, "fixture_points")->descriptor;
  EXPECT_EQ(d->version, "1.0.0");
  EXPECT_FALSE(d->params.empty());
}

TEST(PluginLoader, FirstPluginOfANameWinsAndLaterDuplicatesAreRefused) {
  PluginRegistry reg;
  reg.scan({FIXTURE_PLUGIN_DIR, FIXTURE_PLUGIN_DIR});
  ASSERT_FALSE(reg.refused().empty());
  EXPECT_NE(reg.refused()[0].reason.find("already provided by"), std::string::npos);
}

TEST(PluginLoader, SearchPathStartsWithTheEnvironmentVariable) {
  ::setenv("EQUIVBENCH_PLUGIN_PATH", "/a:/b", 1);
  auto path = plugin_search_path();
  ::unsetenv("EQUIVBENCH_PLUGIN_PATH");
  ASSERT_GE(path.size(), 3u);
  EXPECT_EQ(path[0], "/a");
  EXPECT_EQ(path[1], "/b");
}

}  // namespace
