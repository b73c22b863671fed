// Plugin loader: good test plugins of each kind load, configure and compute; each deliberately
// broken plugin fails with one message naming the plugin and its file, through the loader API
// and through the real `pntfuse validate` (exit 2, exactly one `error:` line, no crash or leak).
#include <pntfuse/value_calls.hpp>
#include "test_util.hpp"

#include <pntfuse/runtime/plugin_loader.hpp>
#include <pntfuse/runtime/scenario.hpp>
#include <pntfuse/version.hpp>

#include <cmath>
#include <mutex>
#include <set>
#include <thread>

namespace {

using namespace pntfuse;
using namespace pntfuse::runtime;
namespace fs = std::filesystem;

const fs::path kPluginDir = PNTFUSE_TEST_PLUGIN_DIR;
const std::string kBinary = PNTFUSE_BINARY;

class CapturingLogger : public Logger {
 public:
  void log(LogLevel, const std::string& message) const override {
    std::lock_guard<std::mutex> lock(mutex_);
    messages_.push_back(message);
  }
  bool enabled(LogLevel) const override { return true; }
  std::vector<std::string> messages() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_;
  }

 private:
  mutable std::mutex mutex_;
  mutable std::vector<std::string> messages_;
};

std::string good_scenario(const std::string& block_plugin = "test_block") {
  return "name: loader-good\n"
         "plugin_paths: [" + kPluginDir.string() + "]\n"
         "trajectory: {file: truth.csv}\n"
         "fusion: {strategy: test_filter, options: {scale_R: 4}}\n"
         "state_blocks:\n"
         "  - plugin: " + block_plugin + "\n"
         "    label: blk\n"
         "    initial_sigma: 2\n"
         "    sigma: 1\n"
         "    tau: 50\n"
         "measurements:\n"
         "  - plugin: test_sensor\n"
         "    label: sens\n"
         "    sigma: 0.5\n";
}

template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(PluginLoader, GoodPluginsOfEachKindLoadConfigureAndCompute) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  const fs::path file = dir.write("s.yaml", good_scenario());
  CapturingLogger logger;
  std::shared_ptr<StateBlock> block;
  std::shared_ptr<FusionStrategy> filter;
  std::shared_ptr<MeasurementProcessor> sensor;
  {
    PluginLoader loader(logger);
    ResolvedScenario r = resolve_scenario(load_scenario(file), loader, logger);
    ASSERT_EQ(r.state_blocks.size(), 1u);
    EXPECT_EQ(r.block_plugins[0].name, "test_block");
    EXPECT_EQ(r.block_plugins[0].version, "1.2.3");
    EXPECT_EQ(r.block_plugins[0].kind, PluginKind::state_block);
    EXPECT_EQ(fs::canonical(r.block_plugins[0].file), fs::canonical(kPluginDir / "test_block.so"));
    EXPECT_EQ(r.measurement_plugins[0].kind, PluginKind::measurement_processor);
    EXPECT_EQ(r.strategy_plugin.name, "test_filter");
    EXPECT_EQ(r.strategy_plugin.kind, PluginKind::fusion_strategy);
    EXPECT_EQ(r.state_blocks[0]->label(), "blk");
    EXPECT_EQ(r.measurements[0]->block_labels(), std::vector<std::string>{"blk"});
    block = r.state_blocks[0];
    sensor = r.measurements[0];
    filter = r.clone_strategy();
  }
  // The loader and the resolved scenario (with the configured strategy) are gone; the instances,
  // the clone too, keep their libraries loaded.
  const std::vector<std::string> messages = logger.messages();
  EXPECT_NE(std::find(messages.begin(), messages.end(), "test_block 'blk' configured"), messages.end())
      << "the plugin did not log through the host's logger";
  EXPECT_EQ(filter->label(), "fusion");

  // Closed form: P_aa(10 s) = e^{-2·10/50}·2² + 1²·(1 − e^{-2·10/50}); update with R = scale_R·0.5² = 1.
  filter->add_block("blk", Eigen::VectorXd::Zero(2), block->initial_covariance());
  filter->propagate(dynamics_of(*block, NavSolution{}, 0.0, 10.0, false));
  const double decay = std::exp(-0.4);
  const double P_prior = decay * 4.0 + (1.0 - decay);
  EXPECT_NEAR(filter->covariance()(0, 0), P_prior, 1e-12);
  const auto model = model_of(*sensor, Measurement{10.0, {}}, NavSolution{}, filter->estimate());
  ASSERT_TRUE(model);
  filter->update(*model);
  EXPECT_NEAR(filter->covariance()(0, 0), P_prior * 1.0 / (P_prior + 1.0), 1e-12);
  EXPECT_NEAR(filter->covariance()(1, 1), P_prior, 1e-12);
  EXPECT_NEAR(filter->covariance()(0, 1), 0.0, 1e-15);
}

TEST(PluginLoader, CloneStrategyGivesAFreshConfiguredInstancePerCallFromManyThreads) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  const fs::path file = dir.write("s.yaml", good_scenario());
  PluginLoader loader(null_logger());
  const ResolvedScenario r = resolve_scenario(load_scenario(file), loader, null_logger());
  std::vector<std::shared_ptr<FusionStrategy>> made(8);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < made.size(); ++i) threads.emplace_back([&, i] { made[i] = r.clone_strategy(); });
  for (std::thread& t : threads) t.join();
  std::set<const FusionStrategy*> distinct{r.strategy.get()};
  for (const auto& s : made) {
    ASSERT_TRUE(s);
    distinct.insert(s.get());
    // Options reached configure(): R scaled by 4.
    s->add_block("blk", Eigen::VectorXd::Zero(1), Eigen::MatrixXd::Constant(1, 1, 3.0));
    MeasurementModel m;
    m.H = Eigen::MatrixXd::Ones(1, 1);
    m.R = Eigen::MatrixXd::Constant(1, 1, 0.25);
    EXPECT_NEAR(s->update(m).S(0, 0), 3.0 + 1.0, 1e-12);
  }
  EXPECT_EQ(distinct.size(), made.size() + 1);
  EXPECT_EQ(r.strategy->num_states(), 0);
}

TEST(PluginLoader, SearchPathIsFrontDirsThenEnvironmentThenBesideTheBinary) {
  ::setenv("PNTFUSE_PLUGIN_PATH", "/opt/a::/opt/b", 1);
  PluginLoader loader(null_logger(), {"/first"});
  ::unsetenv("PNTFUSE_PLUGIN_PATH");
  loader.prepend_dirs({"/scenario"});
  const std::vector<fs::path> expected{"/scenario", "/first", "/opt/a", "/opt/b",
                                       PluginLoader::default_plugin_dir()};
  EXPECT_EQ(loader.search_dirs(), expected);
  EXPECT_EQ(PluginLoader::default_plugin_dir().filename(), "plugins");
}

TEST(PluginLoader, RelativeDirectoriesAreReportedAbsolute) {
  const fs::path relative = fs::relative(kPluginDir, fs::current_path());
  ASSERT_TRUE(relative.is_relative()) << relative;
  PluginLoader loader(null_logger(), {relative});
  loader.prepend_dirs({relative / "."});
  EXPECT_EQ(loader.search_dirs()[0], kPluginDir / "");
  EXPECT_EQ(loader.search_dirs()[1], kPluginDir);
  EXPECT_EQ(loader.open("test_block", PluginKind::state_block)->info().file, kPluginDir / "test_block.so");
  for (const DiscoveredPlugin& p : loader.discover()) EXPECT_TRUE(p.file.is_absolute()) << p.file;
}

struct BrokenCase {
  std::string plugin;
  PluginKind kind;
  std::vector<std::string> message_parts;
};

std::vector<BrokenCase> broken_cases() {
  return {
      {"bad_api_version", PluginKind::state_block,
       {"plugin 'bad_api_version'", "plugin API version " + std::to_string(kPluginApiVersion + 41),
        "this pntfuse has API version " + std::to_string(kPluginApiVersion), "rebuild"}},
      {"bad_layout", PluginKind::state_block,
       {"plugin 'bad_layout'", "has sizeof(UpdateResult) = " + std::to_string(sizeof(UpdateResult) + 8),
        "this pntfuse " + std::to_string(sizeof(UpdateResult)) + " (handshake field sizeof_update_result)",
        "rebuild"}},
      {"bad_no_factory", PluginKind::state_block, {"plugin 'bad_no_factory'", "pntfuse_plugin_create"}},
      {"bad_no_destroy", PluginKind::state_block, {"plugin 'bad_no_destroy'", "its deleter pntfuse_plugin_destroy"}},
      {"bad_kind", PluginKind::state_block, {"plugin 'bad_kind'", "is a measurement_processor, not a state_block"}},
      {"bad_missing_symbol", PluginKind::state_block,
       {"cannot load plugin 'bad_missing_symbol'", "pntfuse_test_function_nobody_defines"}},
  };
}

TEST(PluginLoader, BrokenLibrariesAreRefusedByNameAndFile) {
  for (const BrokenCase& c : broken_cases()) {
    PluginLoader loader(null_logger(), {kPluginDir});
    const std::string message = message_of([&] { loader.open(c.plugin, c.kind); });
    EXPECT_NE(message.find((kPluginDir / (c.plugin + ".so")).string()), std::string::npos) << message;
    for (const std::string& part : c.message_parts) EXPECT_NE(message.find(part), std::string::npos) << message;
  }
}

TEST(PluginLoader, FactoryAndConfigureExceptionsAreTranslated) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  for (const auto& [plugin, what] : std::vector<std::pair<std::string, std::string>>{
           {"bad_ctor_throws", "the plugin's constructor failed: constructor exploded"},
           {"bad_configure_throws", "failed: configure exploded"}}) {
    const fs::path file = dir.write(plugin + ".yaml", good_scenario(plugin));
    PluginLoader loader(null_logger());
    std::string message;
    try {
      resolve_scenario(load_scenario(file), loader, null_logger());
    } catch (const ConfigError& e) {
      message = e.what();
      EXPECT_EQ(e.where(), file.string() + ":6:5");  // the state_blocks[0] entry
      EXPECT_EQ(e.key(), "state_blocks[0]");
    }
    EXPECT_NE(message.find(what), std::string::npos) << message;
    EXPECT_NE(message.find("label 'blk', plugin '" + plugin + "' (" + (kPluginDir / (plugin + ".so")).string()),
              std::string::npos)
        << message;
  }
}

TEST(PluginLoader, NotFoundListsTheDirectoriesSearchedAndThePluginsThere) {
  PluginLoader loader(null_logger(), {kPluginDir, "/nonexistent-pntfuse-dir"});
  const std::string message = message_of([&] { loader.open("test_blok", PluginKind::state_block); });
  EXPECT_NE(message.find("plugin 'test_blok' not found; searched: " + kPluginDir.string() + " (bad_api_version, "),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("test_block, test_filter, test_sensor)"), std::string::npos) << message;
  EXPECT_NE(message.find("/nonexistent-pntfuse-dir (no such directory)"), std::string::npos) << message;
  EXPECT_NE(message.find("did you mean 'test_block'?"), std::string::npos) << message;
  EXPECT_NE(message_of([&] { loader.open("../plugins/test_block", PluginKind::state_block); })
                .find("'../plugins/test_block' is not a plugin name"),
            std::string::npos);
}

TEST(PluginLoader, DiscoverReportsGoodAndBrokenPlugins) {
  PluginLoader loader(null_logger(), {kPluginDir});
  std::map<std::string, DiscoveredPlugin> found;
  for (DiscoveredPlugin& p : loader.discover())
    if (p.file.parent_path() == kPluginDir) found[p.name] = p;
  ASSERT_EQ(found.size(), 11u);
  for (const char* good : {"test_block", "test_sensor", "test_filter", "bad_kind", "bad_configure_throws",
                           "bad_ctor_throws"})
    EXPECT_TRUE(found[good].library) << good << ": " << found[good].error;
  for (const char* bad : {"bad_api_version", "bad_layout", "bad_no_factory", "bad_no_destroy", "bad_missing_symbol"}) {
    EXPECT_FALSE(found[bad].library) << bad;
    EXPECT_NE(found[bad].error.find(bad), std::string::npos) << found[bad].error;
  }
  EXPECT_EQ(found["test_sensor"].library->info().version, "0.4.0");
}

// Through the real binary: exit 2 and exactly one line on stderr, "error: <scenario>:6:5: ..."
// naming the plugin and its file.
TEST(PluginLoaderCli, EveryBrokenPluginGivesOneErrorLineAndExitCode2) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  for (const std::string plugin : {"bad_api_version", "bad_layout", "bad_no_factory", "bad_no_destroy", "bad_kind",
                                   "bad_missing_symbol", "bad_ctor_throws", "bad_configure_throws"}) {
    dir.write(plugin + ".yaml", good_scenario(plugin));
    const auto r = pntfuse::test::run_command(kBinary, "validate " + plugin + ".yaml", dir.path());
    EXPECT_EQ(r.exit_code, 2) << plugin << ": " << r.err;
    const auto errors = r.err_lines_starting("error: ");
    ASSERT_EQ(errors.size(), 1u) << plugin << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << plugin << ": " << r.err;
    EXPECT_EQ(errors[0].rfind("error: " + plugin + ".yaml:6:", 0), 0u) << errors[0];
    EXPECT_NE(errors[0].find("plugin '" + plugin + "'"), std::string::npos) << errors[0];
    EXPECT_NE(errors[0].find((kPluginDir / (plugin + ".so")).string()), std::string::npos) << errors[0];
  }
}

TEST(PluginLoaderCli, GoodPluginsValidate) {
  pntfuse::test::TempDir dir;
  dir.write("truth.csv", pntfuse::test::stationary_truth_csv());
  dir.write("s.yaml", good_scenario());
  const auto r = pntfuse::test::run_command(kBinary, "validate s.yaml", dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "ok: loader-good (covariance), 1 blocks, 1 measurements, 2 states\n");
}

}  // namespace
