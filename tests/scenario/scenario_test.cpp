// Scenario loading: every host key round-trips with its default when omitted; each kind of bad
// input fails with the exact file:line:col and key; --set overrides; plugin-level errors
// (configure, unknown block, unknown keys) through resolve_scenario with the test plugins.
#include "../loader/test_util.hpp"

#include <sys/stat.h>

#include <pntfuse/runtime/scenario.hpp>

namespace {

using namespace pntfuse;
using namespace pntfuse::runtime;
namespace fs = std::filesystem;

const fs::path kPluginDir = PNTFUSE_TEST_PLUGIN_DIR;

// Replaces 1-based line `line` of `text` by `replacement` (which may hold several lines).
std::string with_line(const std::string& text, int line, const std::string& replacement) {
  std::istringstream in(text);
  std::string out, l;
  for (int n = 1; std::getline(in, l); ++n) out += (n == line ? replacement : l) + "\n";
  return out;
}

struct Failure {
  std::string where, key, what;
};

template <class F>
Failure failure_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return {e.where(), e.key(), e.what()};
  }
  return {"<no error>", "", ""};
}

const std::string kFull =
    "name: full\n"                                              // 1
    "mode: monte_carlo\n"                                       // 2
    "plugin_paths: [plugins, /abs/plugins]\n"                   // 3
    "trajectory:\n"                                             // 4
    "  file: ../data/truth.csv\n"                               // 5
    "  start: 10\n"                                             // 6
    "  duration: 300\n"                                         // 7
    "  columns: {t: time, lat_deg: lat}\n"                      // 8
    "propagation:\n"                                            // 9
    "  dt: 0.5\n"                                               // 10
    "fusion:\n"                                                 // 11
    "  strategy: ukf\n"                                         // 12
    "  feedback: {enabled: true, interval: 60}\n"               // 13
    "  options: {alpha: 0.001}\n"                               // 14
    "state_blocks:\n"                                           // 15
    "  - plugin: pinson15_ned\n"                                // 16
    "    label: ins\n"                                          // 17
    "    imu: hg9900\n"                                         // 18
    "  - plugin: fogm\n"                                        // 19
    "    label: map_bias\n"                                     // 20
    "    sigma: 10\n"                                           // 21
    "measurements:\n"                                           // 22
    "  - plugin: body_velocity\n"                               // 23
    "    label: doppler\n"                                      // 24
    "    sigma: 0.03\n"                                         // 25
    "    interval: 2\n"                                         // 26
    "    active: [{from: 0, to: 100}, {from: 200, to: 300}]\n"  // 27
    "  - plugin: altitude\n"                                    // 28
    "monte_carlo:\n"                                            // 29
    "  runs: 50\n"                                              // 30
    "  seed: 7\n"                                               // 31
    "  imu_rate: 200\n"                                         // 32
    "  saved_runs: 5\n"                                         // 33
    "  threads: 2\n"                                            // 34
    "output:\n"                                                 // 35
    "  dir: results\n"                                          // 36
    "  plots: false\n"                                          // 37
    "  plot_format: svg\n"                                      // 38
    "error_budget: true\n";                                     // 39

TEST(Scenario, EveryHostKeyRoundTrips) {
  pntfuse::test::TempDir dir;
  const fs::path file = dir.write("full.yaml", kFull);
  const Scenario s = load_scenario(file);
  EXPECT_EQ(s.name, "full");
  EXPECT_EQ(s.mode, Mode::monte_carlo);
  EXPECT_EQ(s.plugin_paths, (std::vector<fs::path>{dir.path() / "plugins", "/abs/plugins"}));
  EXPECT_EQ(s.trajectory.file, (dir.path() / "../data/truth.csv").lexically_normal());
  EXPECT_EQ(s.trajectory.start_s, 10.0);
  EXPECT_EQ(s.trajectory.duration_s, 300.0);
  EXPECT_EQ(s.trajectory.columns, (ColumnMapping{{"t", "time"}, {"lat_deg", "lat"}}));
  EXPECT_EQ(s.propagation_dt_s, 0.5);
  EXPECT_EQ(s.fusion.strategy, "ukf");
  EXPECT_TRUE(s.fusion.feedback.enabled);
  EXPECT_EQ(s.fusion.feedback.interval_s, 60.0);
  ASSERT_TRUE(s.fusion.options);
  EXPECT_EQ(s.fusion.options->number("alpha"), 0.001);
  ASSERT_EQ(s.state_blocks.size(), 2u);
  EXPECT_EQ(s.state_blocks[0].plugin, "pinson15_ned");
  EXPECT_EQ(s.state_blocks[0].label, "ins");
  EXPECT_EQ(s.state_blocks[0].node.string("imu"), "hg9900");
  EXPECT_EQ(s.state_blocks[1].label, "map_bias");
  EXPECT_EQ(s.state_blocks[1].node.number("sigma"), 10.0);
  ASSERT_EQ(s.measurements.size(), 2u);
  EXPECT_EQ(s.measurements[0].label, "doppler");
  EXPECT_EQ(s.measurements[0].interval_s, 2.0);
  ASSERT_EQ(s.measurements[0].active.size(), 2u);
  EXPECT_EQ(s.measurements[0].active[1].from_s, 200.0);
  EXPECT_EQ(s.measurements[0].active[1].to_s, 300.0);
  EXPECT_EQ(s.measurements[1].plugin, "altitude");
  EXPECT_EQ(s.measurements[1].label, "altitude");  // label defaults to the plugin name
  EXPECT_EQ(s.measurements[1].interval_s, 1.0);
  EXPECT_TRUE(s.measurements[1].active.empty());
  EXPECT_EQ(s.monte_carlo.runs, 50);
  EXPECT_EQ(s.monte_carlo.seed, 7u);
  EXPECT_EQ(s.monte_carlo.imu_rate_hz, 200.0);
  EXPECT_EQ(s.monte_carlo.saved_runs, 5);
  EXPECT_EQ(s.monte_carlo.threads, 2);
  EXPECT_EQ(s.output.dir, dir.path() / "results");
  EXPECT_FALSE(s.output.plots);
  EXPECT_EQ(s.output.plot_format, "svg");
  EXPECT_TRUE(s.error_budget);
  // Host keys are all consumed; of the plugin keys, the ones read above too, so the first
  // unread key left is the Doppler sensor's own sigma.
  const Failure f = failure_of([&] { reject_unknown_keys(*s.document); });
  EXPECT_EQ(f.key, "measurements[0].sigma");
  EXPECT_EQ(f.where, file.string() + ":25:5");
}

TEST(Scenario, DefaultsWhereOmitted) {
  pntfuse::test::TempDir dir;
  const fs::path file = dir.write("minimal.yaml", "trajectory: {file: t.csv}\nstate_blocks:\n  - plugin: fogm\n");
  const Scenario s = load_scenario(file);
  const MonteCarloOptions mc;
  EXPECT_EQ(s.name, "minimal");
  EXPECT_EQ(s.mode, Mode::covariance);
  EXPECT_TRUE(s.plugin_paths.empty());
  EXPECT_FALSE(s.trajectory.start_s);
  EXPECT_FALSE(s.trajectory.duration_s);
  EXPECT_EQ(s.propagation_dt_s, 1.0);
  EXPECT_EQ(s.fusion.strategy, "ekf");
  EXPECT_TRUE(s.fusion.feedback.enabled);  // closed loop unless asked otherwise
  EXPECT_EQ(s.fusion.feedback.interval_s, 0.0);
  EXPECT_FALSE(s.fusion.options);
  EXPECT_EQ(s.state_blocks[0].label, "fogm");
  EXPECT_TRUE(s.measurements.empty());
  EXPECT_EQ(s.monte_carlo.runs, mc.runs);
  EXPECT_EQ(s.monte_carlo.seed, mc.seed);
  EXPECT_EQ(s.monte_carlo.imu_rate_hz, mc.imu_rate_hz);
  EXPECT_EQ(s.monte_carlo.saved_runs, mc.saved_runs);
  EXPECT_EQ(s.monte_carlo.threads, 0);
  EXPECT_EQ(s.output.dir, dir.path() / "out" / "minimal");
  EXPECT_TRUE(s.output.plots);
  EXPECT_EQ(s.output.plot_format, "png");
  EXPECT_FALSE(s.error_budget);
  EXPECT_NO_THROW(reject_unknown_keys(*s.document));
}

const std::string kBase =
    "name: err\n"                                              // 1
    "trajectory:\n"                                            // 2
    "  file: t.csv\n"                                          // 3
    "  duration: 100\n"                                        // 4
    "propagation:\n"                                           // 5
    "  dt: 1\n"                                                // 6
    "state_blocks:\n"                                          // 7
    "  - plugin: fogm\n"                                       // 8
    "    label: a\n"                                           // 9
    "measurements:\n"                                          // 10
    "  - plugin: altitude\n"                                   // 11
    "    label: baro\n"                                        // 12
    "    interval: 1\n"                                        // 13
    "    active: [{from: 0, to: 10}, {from: 20, to: 30}]\n"    // 14
    "monte_carlo:\n"                                           // 15
    "  runs: 10\n";                                            // 16

struct BadCase {
  int line;
  std::string replacement;
  std::string where;  // ":line:col"
  std::string key;
  std::string message;
};

TEST(Scenario, BadInputNamesFileLineColumnAndKey) {
  const std::vector<BadCase> cases = {
      {1, "mode: fast", ":1:1", "mode", "expected one of covariance, monte_carlo, got 'fast'"},
      {4, "  duration: 0", ":4:3", "trajectory.duration", "expected a positive number, got 0"},
      {4, "  duration: -5", ":4:3", "trajectory.duration", "expected a positive number, got -5"},
      {4, "  duration: long", ":4:3", "trajectory.duration", "expected a number, got 'long'"},
      {6, "  dt: 0", ":6:3", "propagation.dt", "expected a positive number, got 0"},
      {6, "  dt: [1, 2]", ":6:3", "propagation.dt", "expected a number"},
      {13, "    interval: 0", ":13:5", "measurements[0].interval", "expected a positive number, got 0"},
      {14, "    active: [{from: 0, to: 10}, {from: 5, to: 30}]", ":14:34", "measurements[0].active[1].from",
       "without overlap"},
      {14, "    active: [{from: 0, to: 10}, {from: 20, to: 15}]", ":14:44", "measurements[0].active[1].to",
       "expected to > from"},
      {16, "  runs: 0", ":16:3", "monte_carlo.runs", "expected an integer >= 1, got 0"},
      {16, "  runs: many", ":16:3", "monte_carlo.runs", "expected an integer, got 'many'"},
      {16, "  runs: 10\n  runs: 20", ":17:3", "monte_carlo.runs", "duplicate key"},
      {12, "    label: a", ":12:5", "measurements[0].label", "duplicate label 'a' (also used by state_blocks[0]"},
      {9, "    label: a.b", ":9:5", "state_blocks[0].label", "expected a label of letters"},
      {7, "state_blocks: []\nleft_over:", ":7:1", "state_blocks", "expected a non-empty list"},
      {3, "  fil: t.csv", ":3:3", "trajectory.file", "missing required key"},
  };
  pntfuse::test::TempDir dir;
  for (const BadCase& c : cases) {
    const fs::path file = dir.write("bad.yaml", with_line(kBase, c.line, c.replacement));
    const Failure f = failure_of([&] { load_scenario(file); });
    EXPECT_EQ(f.where, file.string() + c.where) << c.replacement << ": " << f.what;
    EXPECT_EQ(f.key, c.key) << c.replacement << ": " << f.what;
    EXPECT_NE(f.what.find(c.message), std::string::npos) << c.replacement << ": " << f.what;
  }
}

TEST(Scenario, UnknownHostKeysAreRejectedWithASuggestion) {
  pntfuse::test::TempDir dir;
  const std::vector<BadCase> cases = {
      {4, "  duraton: 100", ":4:3", "trajectory.duraton", "unknown key (did you mean 'duration'?)"},
      {15, "monte_carl:", ":15:1", "monte_carl", "unknown key (did you mean 'monte_carlo'?)"},
      {13, "    intervall: 1", ":13:5", "measurements[0].intervall", "unknown key (did you mean 'interval'?)"},
      {1, "name: err\nwhatever: 1\nother: 2", ":2:1", "whatever", "unknown key; also unknown: other"},
  };
  for (const BadCase& c : cases) {
    const fs::path file = dir.write("bad.yaml", with_line(kBase, c.line, c.replacement));
    const Scenario s = load_scenario(file);
    const Failure f = failure_of([&] { reject_unknown_keys(*s.document); });
    EXPECT_EQ(f.where, file.string() + c.where) << c.replacement << ": " << f.what;
    EXPECT_EQ(f.key, c.key) << c.replacement;
    EXPECT_NE(f.what.find(c.message), std::string::npos) << c.replacement << ": " << f.what;
  }
}

// Keys never read, at any depth (maps inside read maps, read list elements), in file order;
// unread subtrees are reported once at their root.
TEST(Scenario, UnknownKeysAreTheKeysNeverRead) {
  const ConfigNode root = parse_config("a: 1\nm: {x: 1, typo: 2}\nunread: 3\nl: [{p: 1, q: 2}]\n", "u.yaml");
  root.number("a");
  root.child("m").number("x");
  root.child("l").element(0).number("p");
  const Failure f = failure_of([&] { reject_unknown_keys(root); });
  EXPECT_EQ(f.key, "m.typo");
  EXPECT_EQ(f.where, "u.yaml:2:11");
  EXPECT_NE(f.what.find("unknown key; also unknown: unread, l[0].q"), std::string::npos) << f.what;
}

TEST(Scenario, SyntaxErrorsCarryTheParserLine) {
  pntfuse::test::TempDir dir;
  const fs::path file = dir.write("bad.yaml", with_line(kBase, 14, "    active: [{from: 0, to: 10}"));
  const Failure f = failure_of([&] { load_scenario(file); });
  EXPECT_EQ(f.where.rfind(file.string() + ":1", 0), 0u) << f.what;  // line 14 or 15
}

TEST(Scenario, SetOverridesScalarsListElementsAndNewKeys) {
  pntfuse::test::TempDir dir;
  const fs::path file = dir.write("s.yaml", kBase);
  const Scenario s = load_scenario(file, {"propagation.dt=0.25", "measurements[0].interval=5",
                                          "measurements[0].active[1].to=40", "monte_carlo.seed=99",
                                          "error_budget=true", "plugin_paths=[/opt/x, /opt/y]",
                                          "fusion={strategy: ukf}"});
  EXPECT_EQ(s.propagation_dt_s, 0.25);
  EXPECT_EQ(s.measurements[0].interval_s, 5.0);
  EXPECT_EQ(s.measurements[0].active[1].to_s, 40.0);
  EXPECT_EQ(s.monte_carlo.seed, 99u);
  EXPECT_EQ(s.monte_carlo.runs, 10);
  EXPECT_TRUE(s.error_budget);
  EXPECT_EQ(s.plugin_paths, (std::vector<fs::path>{"/opt/x", "/opt/y"}));
  EXPECT_EQ(s.fusion.strategy, "ukf");
  EXPECT_NO_THROW(reject_unknown_keys(*s.document));
  // An overridden value that is wrong is reported at its key in the file.
  const Failure f = failure_of([&] { load_scenario(file, {"propagation.dt=-1"}); });
  EXPECT_EQ(f.where, file.string() + ":6:3");
  EXPECT_EQ(f.key, "propagation.dt");
  EXPECT_NE(f.what.find("(value from --set 'propagation.dt=-1')"), std::string::npos) << f.what;
}

TEST(Scenario, SetRejectsPathsThatDoNotExist) {
  pntfuse::test::TempDir dir;
  const fs::path file = dir.write("s.yaml", kBase);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"measurements[2].interval=1", "measurements[2].interval: no element [2] in 'measurements' (it has 1)"},
      {"trajectry.file=x", "trajectry.file: no key 'trajectry' in the top level of " + file.string() +
                               " (did you mean 'trajectory'?)"},
      {"outptu.dir=x", "outptu.dir: no key 'outptu' in the top level of " + file.string() +
                           " (did you mean 'output'?)"},
      {"measurements[99999999999999999999].sigma=1",
       "measurements[99999999999999999999].sigma: malformed key path: index '99999999999999999999' is too large"},
      {"propagation.dt.x=1", "propagation.dt.x: 'x': 'propagation.dt' is not a map"},
      {"state_blocks.plugin=x", "state_blocks.plugin: 'plugin': 'state_blocks' is not a map"},
      {"monte_carlo[0]=1", "monte_carlo[0]: [0]: 'monte_carlo' is not a list"},
      {"dt", "dt: expected key.path=value"},
      {"a..b=1", "a..b: malformed key path: empty key"},
  };
  for (const auto& [override_text, message] : cases) {
    const Failure f = failure_of([&] { load_scenario(file, {override_text}); });
    EXPECT_EQ(f.where, "--set") << override_text;
    EXPECT_EQ(f.what.rfind("--set: " + message, 0), 0u) << override_text << ": " << f.what;
  }
}

TEST(Scenario, SetAddsSectionsTheSchemaKnowsAndKeepsQuotedStrings) {
  pntfuse::test::TempDir dir;
  const fs::path file = dir.write("s.yaml", kBase.substr(0, kBase.find("monte_carlo:")));
  ASSERT_EQ(load_scenario(file).monte_carlo.runs, 100);
  const Scenario s = load_scenario(file, {"monte_carlo.runs=40", "output.plots=false", "fusion.feedback.enabled=true",
                                          "measurements[0].label=\"1e3\""});
  EXPECT_EQ(s.monte_carlo.runs, 40);
  EXPECT_FALSE(s.output.plots);
  EXPECT_TRUE(s.fusion.feedback.enabled);
  EXPECT_EQ(s.measurements[0].label, "1e3");
  // A bad value that only --set gave is reported as coming from --set.
  const Failure f = failure_of([&] { load_scenario(file, {"monte_carlo.runs=0"}); });
  EXPECT_EQ(f.where, "--set") << f.what;
  EXPECT_EQ(f.key, "monte_carlo.runs");
}

TEST(Scenario, HostileDocumentsAreRefusedWithALocation) {
  pntfuse::test::TempDir dir;
  const auto error_of = [&](const std::string& text) {
    const fs::path file = dir.write("h.yaml", text);
    return failure_of([&] { load_scenario(file); });
  };
  // A misspelt required key is reported at its own line, with the suggestion.
  const Failure typo = error_of(with_line(kBase, 2, "trajectroy:"));
  EXPECT_EQ(typo.where, (dir.path() / "h.yaml").string() + ":2:1");
  EXPECT_EQ(typo.key, "trajectroy");
  EXPECT_NE(typo.what.find("did you mean 'trajectory'?"), std::string::npos) << typo.what;
  EXPECT_NE(error_of(with_line(kBase, 7, "state_blcks:")).what.find("did you mean 'state_blocks'?"), std::string::npos);
  // Top level not a map, empty, a second document.
  EXPECT_NE(error_of("- a\n- b\n").what.find(":1:1: expected a map of scenario keys (see docs/scenario.md), got a list"),
            std::string::npos);
  EXPECT_NE(error_of("42\n").what.find(":1:1: expected a map of scenario keys (see docs/scenario.md), got a scalar"),
            std::string::npos);
  EXPECT_NE(error_of("").what.find("h.yaml:1: empty scenario"), std::string::npos);
  EXPECT_NE(error_of(kBase + "---\nname: two\n").what.find(":17:1: a second YAML document"), std::string::npos)
      << error_of(kBase + "---\nname: two\n").what;
  // A lone ',' (found by fuzz_scenario: YAML::LoadAll loops forever on it) is an error at once.
  EXPECT_NE(error_of(",").what.find("a second YAML document"), std::string::npos) << error_of(",").what;
  EXPECT_NE(error_of("name: x\n,\n").where, "<no error>");
  // A billion-laughs alias bomb is refused by its expanded size, at once.
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 10; ++i)
    bomb += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [*a" + std::to_string(i - 1) + ", *a" +
            std::to_string(i - 1) + ", *a" + std::to_string(i - 1) + ", *a" + std::to_string(i - 1) + ", *a" +
            std::to_string(i - 1) + ", *a" + std::to_string(i - 1) + ", *a" + std::to_string(i - 1) + ", *a" +
            std::to_string(i - 1) + ", *a" + std::to_string(i - 1) + ", *a" + std::to_string(i - 1) + "]\n";
  EXPECT_NE(error_of(bomb).what.find("expands to more than 1000000 nodes"), std::string::npos) << error_of(bomb).what;
  EXPECT_NE(error_of(std::string(2000, '[') + std::string(2000, ']')).what.find("nested too deeply"), std::string::npos);
  // A name is not a path: the default output directory stays below out/.
  const fs::path escape = dir.write("e.yaml", with_line(kBase, 1, "name: ../../../escape"));
  const Scenario e = load_scenario(escape);
  EXPECT_EQ(e.name, "../../../escape");
  EXPECT_EQ(e.output.dir.parent_path(), dir.path() / "out");
  EXPECT_EQ(e.output.dir.filename().string().find('/'), std::string::npos);
  EXPECT_NE(e.output.dir.filename().string().front(), '.');
  EXPECT_NE(error_of(with_line(kBase, 1, "name: \"a\\x01b\"")).what.find("printable UTF-8"), std::string::npos);
  EXPECT_NE(error_of(with_line(kBase, 1, "name: \"\xff\xfe\"")).where.find("h.yaml"), std::string::npos);
  EXPECT_NE(error_of(kBase + "output: {dir: ''}\n").what.find("output.dir: expected an output directory"),
            std::string::npos);
  // Not a regular file.
  EXPECT_NE(failure_of([&] { load_scenario(dir.path()); }).what.find("is a directory"), std::string::npos);
  const fs::path fifo = dir.path() / "fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(failure_of([&] { load_scenario(fifo); }).what.find("not a regular file"), std::string::npos);
}

TEST(Scenario, SizesImpliedByTheScenarioAreBoundedAtTheirKey) {
  pntfuse::test::TempDir dir;
  const fs::path file = dir.write("s.yaml", kBase);
  const auto sizes_error = [&](const std::vector<std::string>& sets, double length_s) {
    const Scenario s = load_scenario(file, sets);
    return failure_of([&] { check_scenario_sizes(s, length_s); });
  };
  EXPECT_EQ(sizes_error({}, 100).where, "<no error>");
  const Failure dt = sizes_error({"propagation.dt=1e-9"}, 100);
  EXPECT_EQ(dt.where, file.string() + ":6:3");
  EXPECT_EQ(dt.key, "propagation.dt");
  EXPECT_NE(dt.what.find("implies 1e+11 propagation epochs over the 100 s run"), std::string::npos) << dt.what;
  const Failure interval = sizes_error({"measurements[0].interval=1e-9"}, 100);
  EXPECT_EQ(interval.where, file.string() + ":13:5");
  EXPECT_NE(interval.what.find("updates of 'baro'"), std::string::npos) << interval.what;
  const Failure runs = sizes_error({"mode=monte_carlo", "monte_carlo.runs=1000000000000"}, 100);
  EXPECT_EQ(runs.where, file.string() + ":16:3");
  EXPECT_EQ(runs.key, "monte_carlo.runs");
  const Failure imu = sizes_error({"mode=monte_carlo", "monte_carlo.imu_rate=1e9"}, 100);
  EXPECT_EQ(imu.key, "monte_carlo.imu_rate");
  EXPECT_NE(imu.what.find("implies 1e+11 IMU samples"), std::string::npos) << imu.what;
}

// Plugin-level validation through resolve_scenario with the loader's test plugins.
std::string resolvable() {
  return "name: res\n"                                                // 1
         "plugin_paths: [" + kPluginDir.string() + "]\n"              // 2
         "trajectory: {file: t.csv}\n"                                // 3
         "fusion: {strategy: test_filter}\n"                          // 4
         "state_blocks:\n"                                            // 5
         "  - plugin: test_block\n"                                   // 6
         "    label: blk\n"                                           // 7
         "    initial_sigma: 1\n"                                     // 8
         "    tau: 10\n"                                              // 9
         "measurements:\n"                                            // 10
         "  - plugin: test_sensor\n"                                  // 11
         "    label: sens\n"                                          // 12
         "    sigma: 0.5\n"                                           // 13
         "    block: blk\n";                                          // 14
}

TEST(Scenario, PluginErrorsNameFileLineColumnAndKey) {
  const std::string plugin_note = " [label 'blk', plugin 'test_block' (" + (kPluginDir / "test_block.so").string() + ")]";
  const std::vector<BadCase> cases = {
      {8, "    initial_sigma: -1", ":8:5", "state_blocks[0].initial_sigma",
       "expected a number >= 0, got -1" + plugin_note},
      {9, "    tau: 0", ":9:5", "state_blocks[0].tau", "expected a positive number, got 0"},
      {14, "    block: nope", ":14:5", "measurements[0].block",
       "measurement 'sens' references state block 'nope', which does not exist (blocks: blk)"},
      {13, "    sigmaa: 0.5", ":11:5", "measurements[0].sigma", "missing required key"},
      {9, "    taux: 10", ":9:5", "state_blocks[0].taux", "unknown key"},
      {4, "fusion: {strategy: test_filter, options: {scale_r: 2}}", ":4:43", "fusion.options.scale_r", "unknown key"},
      {4, "fusion: {strategy: no_such_filter}", ":4:10", "fusion.strategy", "plugin 'no_such_filter' not found; searched: " + kPluginDir.string()},
      {6, "  - plugin: test_sensor", ":6:5", "state_blocks[0].plugin", "is a measurement_processor, not a state_block"},
  };
  pntfuse::test::TempDir dir;
  for (const BadCase& c : cases) {
    const fs::path file = dir.write("bad.yaml", with_line(resolvable(), c.line, c.replacement));
    PluginLoader loader(null_logger());
    const Failure f = failure_of([&] { resolve_scenario(load_scenario(file), loader, null_logger()); });
    EXPECT_EQ(f.where, file.string() + c.where) << c.replacement << ": " << f.what;
    EXPECT_EQ(f.key, c.key) << c.replacement << ": " << f.what;
    EXPECT_NE(f.what.find(c.message), std::string::npos) << c.replacement << ": " << f.what;
  }
  // The unchanged scenario resolves, and trajectory bounds are checked against the file's span.
  const fs::path file = dir.write("good.yaml", with_line(resolvable(), 3, "trajectory: {file: t.csv, start: 5, duration: 96}"));
  PluginLoader loader(null_logger());
  const ResolvedScenario r = resolve_scenario(load_scenario(file), loader, null_logger());
  EXPECT_EQ(r.measurements[0]->block_labels(), std::vector<std::string>{"blk"});
  const Failure span = failure_of([&] { check_trajectory_span(r.scenario, 0.0, 100.0); });
  EXPECT_EQ(span.where, file.string() + ":3:37");
  EXPECT_EQ(span.key, "trajectory.duration");
  EXPECT_NO_THROW(check_trajectory_span(r.scenario, 0.0, 101.0));
}

}  // namespace
