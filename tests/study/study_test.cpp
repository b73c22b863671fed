// `pntfuse study` end to end on the figure-eight Doppler LiDAR scenario (390 s, a fraction of a
// second per case): study.csv against single `pntfuse run`s of the same cases, resume, -j
// independence, located errors, requirement search against a dense scan, sensitivity against a
// hand finite difference.
#include "../e2e_covariance/support.hpp"
#include "../report/fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <sstream>
#include <thread>

namespace pntfuse::e2e {
namespace {

const fs::path kBase = kConfigs / "figure8_doppler_lidar.yaml";

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string cell; std::getline(s, cell, ',');) out.push_back(cell);
  return out;
}

// study.csv (or search.csv, sensitivity.csv) as rows of named text cells.
std::vector<std::map<std::string, std::string>> read_rows(const fs::path& file) {
  const std::vector<std::string> lines = read_lines(file);
  const std::vector<std::string> header = cells(lines.at(0));
  std::vector<std::map<std::string, std::string>> rows;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const std::vector<std::string> c = cells(lines[r]);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < c.size(); ++i) row[header[i]] = c[i];
    rows.push_back(row);
  }
  return rows;
}

fs::path write_study(const fs::path& dir, const std::string& name, const std::string& body) {
  const fs::path file = dir / (name + ".yaml");
  std::ofstream(file) << "name: " << name << "\nbase: " << kBase.string() << "\n" << body;
  return file;
}

pntfuse::test::CommandResult pntfuse(const std::string& args, const fs::path& dir) {
  return pntfuse::test::run_command(PNTFUSE_BINARY, args, dir);
}

double max_horizontal(const Table& cov) {
  double m = 0.0;
  for (std::size_t r = 0; r < cov.rows(); ++r)
    m = std::max(m, std::hypot(cov.col("ins.pos_n")[r], cov.col("ins.pos_e")[r]));
  return m;
}

const char* const kGrid = R"(vary:
  - key: measurements[doppler_lidar].sigma
    values: [0.01, 0.1]
  - key: state_blocks[ins].imu
    values: [hg9900, hg1700]
metrics:
  - {name: horiz_3s_max, quantity: horizontal_position, max_between: [0, end], scale: 3}
  - {name: tilt_d_end, quantity: ins.tilt_d, at: end}
  - {name: time_to_1m, quantity: horizontal_position, first_exceeds: 1.0}
  - {name: along_end, quantity: along_track_position, at: end}
  - {name: cross_end, quantity: cross_track_position, at: end}
  - {name: horiz_end, quantity: horizontal_position, at: end}
requirements:
  - {metric: horiz_3s_max, max: 5}
)";

TEST(Study, CsvValuesEqualSingleRunsOfTheSameCases) {
  pntfuse::test::TempDir work;
  const fs::path study = write_study(work.path(), "grid", kGrid);
  const auto result = pntfuse("study '" + study.string() + "' -o out -j 2 -q", work.path());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto rows = read_rows(work.path() / "out" / "study.csv");
  ASSERT_EQ(rows.size(), 4u);
  // Grid order: the last key varies fastest.
  EXPECT_EQ(rows[0].at("measurements[doppler_lidar].sigma"), "0.01");
  EXPECT_EQ(rows[0].at("state_blocks[ins].imu"), "hg9900");
  EXPECT_EQ(rows[1].at("state_blocks[ins].imu"), "hg1700");
  EXPECT_EQ(rows[2].at("measurements[doppler_lidar].sigma"), "0.1");
  for (const auto& row : rows) {
    ASSERT_EQ(row.at("status"), "ok");
    const std::string id = row.at("case");
    // The same case as a plain run, addressing the list entries by index.
    const RunOutput single = run_pntfuse(kBase, work.path(), "single" + id,
                                         "--set measurements[0].sigma=" + row.at("measurements[doppler_lidar].sigma") +
                                             " --set state_blocks[0].imu=" + row.at("state_blocks[ins].imu"));
    EXPECT_EQ(pntfuse::test::read_text(work.path() / "out" / "cases" / id / "covariance.csv"),
              pntfuse::test::read_text(single.dir / "covariance.csv"))
        << "case " << id;
    const Table& cov = single.covariance;
    const double horiz_3s_max = 3.0 * max_horizontal(cov);
    EXPECT_NEAR(std::stod(row.at("horiz_3s_max")), horiz_3s_max, 1e-8 * horiz_3s_max);
    EXPECT_NEAR(std::stod(row.at("tilt_d_end")), cov.col("ins.tilt_d").back(), 1e-8 * cov.col("ins.tilt_d").back());
    EXPECT_EQ(row.at("pass_horiz_3s_max"), horiz_3s_max <= 5 ? "pass" : "fail");
    std::string first = "never";
    for (std::size_t r = 0; r < cov.rows(); ++r)
      if (std::hypot(cov.col("ins.pos_n")[r], cov.col("ins.pos_e")[r]) > 1.0) {
        first = std::to_string(static_cast<long>(cov.col("t")[r] - cov.col("t")[0]));
        break;
      }
    EXPECT_EQ(row.at("time_to_1m"), first);
    // Along and cross track split the horizontal variance.
    const double along = std::stod(row.at("along_end")), cross = std::stod(row.at("cross_end")),
                 horiz = std::stod(row.at("horiz_end"));
    EXPECT_NEAR(along * along + cross * cross, horiz * horiz, 1e-9 * horiz * horiz);
  }
  // The coarse LiDAR and the tactical IMU are worse.
  EXPECT_GT(std::stod(rows[3].at("horiz_3s_max")), std::stod(rows[0].at("horiz_3s_max")));
}

TEST(Study, ResumeRerunsNothingAndThreadCountDoesNotChangeTheTable) {
  pntfuse::test::TempDir work;
  const fs::path study = write_study(work.path(), "grid", kGrid);
  const auto one = pntfuse("study '" + study.string() + "' -o j1 -j 1", work.path());
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_NE(one.out.find("4 cases (4 run, 0 reused"), std::string::npos) << one.out;
  const auto two = pntfuse("study '" + study.string() + "' -o j2 -j 2", work.path());
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const std::string csv = pntfuse::test::read_text(work.path() / "j1" / "study.csv");
  EXPECT_EQ(csv, pntfuse::test::read_text(work.path() / "j2" / "study.csv"));

  const auto again = pntfuse("study '" + study.string() + "' -o j1 -j 2", work.path());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("4 cases (0 run, 4 reused"), std::string::npos) << again.out;
  EXPECT_EQ(csv, pntfuse::test::read_text(work.path() / "j1" / "study.csv"));

  // A changed case (one value) reruns only the cases it touches.
  std::string changed = kGrid;
  changed.replace(changed.find("[0.01, 0.1]"), 11, "[0.01, 0.2]");
  const fs::path edited = write_study(work.path(), "grid", changed);
  const auto partial = pntfuse("study '" + edited.string() + "' -o j1 -j 2", work.path());
  ASSERT_EQ(partial.exit_code, 0) << partial.err;
  EXPECT_NE(partial.out.find("4 cases (2 run, 2 reused"), std::string::npos) << partial.out;
}

TEST(Study, BadVariedKeyIsLocatedWithASuggestionAndValidateCountsCases) {
  pntfuse::test::TempDir work;
  std::string bad = kGrid;
  bad.replace(bad.find("doppler_lidar].sigma"), 20, "doppler_lidr].sigma");
  const fs::path study = write_study(work.path(), "bad", bad);
  const auto r = pntfuse("validate '" + study.string() + "'", work.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: " + study.string() + ":4:5: vary[0].key: measurements[doppler_lidr].sigma: no entry "
                       "labelled 'doppler_lidr' in 'measurements' (did you mean 'doppler_lidar'?)"),
            std::string::npos)
      << r.err;

  std::string bad_value = kGrid;
  bad_value.replace(bad_value.find("[0.01, 0.1]"), 11, "[0.01, -1]");
  const fs::path study2 = write_study(work.path(), "bad_value", bad_value);
  const auto v = pntfuse("study '" + study2.string() + "' -o out", work.path());
  EXPECT_EQ(v.exit_code, 2);
  EXPECT_NE(v.err.find("error: " + study2.string() + ":5:"), std::string::npos) << v.err;
  EXPECT_NE(v.err.find(": vary[0].values[1]: case 003 (measurements[doppler_lidar].sigma=-1, "
                       "state_blocks[ins].imu=hg9900): "),
            std::string::npos)
      << v.err;
  EXPECT_NE(v.err.find("measurements[0].sigma"), std::string::npos) << v.err;
  EXPECT_FALSE(fs::exists(work.path() / "out" / "study.csv"));  // nothing ran

  const fs::path good = write_study(work.path(), "good", kGrid);
  const auto ok = pntfuse("validate '" + good.string() + "'", work.path());
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("ok: study good: 4 cases"), std::string::npos) << ok.out;
}

TEST(Study, LabelAddressedKeysInPlainSetWithSuggestions) {
  pntfuse::test::TempDir work;
  const RunOutput by_label = run_pntfuse(kBase, work.path(), "label", "--set 'measurements[doppler_lidar].sigma=0.1'");
  const RunOutput by_index = run_pntfuse(kBase, work.path(), "index", "--set 'measurements[0].sigma=0.1'");
  EXPECT_EQ(pntfuse::test::read_text(by_label.dir / "covariance.csv"), pntfuse::test::read_text(by_index.dir / "covariance.csv"));
  const auto typo = pntfuse("validate '" + kBase.string() + "' --set 'measurements[lidar].sigma=0.1'", work.path());
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("error: --set: measurements[lidar].sigma: no entry labelled 'lidar' in 'measurements'"),
            std::string::npos)
      << typo.err;
  const auto bad = pntfuse("validate '" + kBase.string() + "' --set 'measurements[baro].sigma=-2'", work.path());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("measurements[1].sigma: expected values > 0"), std::string::npos) << bad.err;
}

const char* const kLidarMetric = R"(metrics:
  - {name: horiz_3s_max, quantity: horizontal_position, max_between: [0, end], scale: 3}
requirements:
  - {metric: horiz_3s_max, max: 5}
)";

TEST(Study, SearchAgreesWithADenseScan) {
  pntfuse::test::TempDir work;
  const fs::path scan = write_study(work.path(), "scan",
                                    std::string("vary:\n  - key: measurements[doppler_lidar].sigma\n"
                                                "    range: {from: 0.003, to: 1, steps: 60, log: true}\n") +
                                        kLidarMetric);
  const auto s = pntfuse("study '" + scan.string() + "' -o scan -q", work.path());
  ASSERT_EQ(s.exit_code, 0) << s.err;
  double last_pass = 0.0, first_fail = 0.0;
  for (const auto& row : read_rows(work.path() / "scan" / "study.csv")) {
    const double sigma = std::stod(row.at("measurements[doppler_lidar].sigma"));
    if (row.at("pass") == "pass" && first_fail == 0.0) last_pass = sigma;
    if (row.at("pass") == "fail" && first_fail == 0.0) first_fail = sigma;
  }
  ASSERT_GT(last_pass, 0.0) << "the threshold should cut the scanned range";
  ASSERT_GT(first_fail, 0.0);

  const fs::path search = write_study(
      work.path(), "search",
      std::string(kLidarMetric) +
          "search: {key: 'measurements[doppler_lidar].sigma', range: [0.003, 1], tolerance: 0.01, log: true}\n");
  const auto r = pntfuse("study '" + search.string() + "' -o search -q", work.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = read_rows(work.path() / "search" / "search.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("status"), "found");
  const double found = std::stod(rows[0].at("measurements[doppler_lidar].sigma"));
  const double failing = std::stod(rows[0].at("failing_value"));
  EXPECT_LE(failing / found, 1.01 + 1e-12);
  // The boundary lies in the final bracket [found, failing] and between the scan's last passing
  // and first failing values.
  EXPECT_GT(failing, last_pass);
  EXPECT_LT(found, first_fail);
  EXPECT_GE(found * 1.01, last_pass);
}

TEST(Study, SensitivityEqualsAHandFiniteDifferenceOfTwoRuns) {
  pntfuse::test::TempDir work;
  const fs::path study = write_study(work.path(), "sens", R"(metrics:
  - {name: horiz_3s_end, quantity: horizontal_position, at: end, scale: 3}
sensitivity:
  relative_step: 0.05
  keys:
    - measurements[doppler_lidar].sigma
    - state_blocks[ins].initial_sigma.velocity
    - measurements[baro].sigma
)");
  const auto r = pntfuse("study '" + study.string() + "' -o out -q", work.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = read_rows(work.path() / "out" / "sensitivity.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].at("key"), "measurements[doppler_lidar].sigma");  // ranked: the LiDAR dominates
  EXPECT_EQ(rows[0].at("rank"), "1");
  const auto& row = rows[0];
  EXPECT_EQ(row.at("base_value"), "0.03");
  const RunOutput minus = run_pntfuse(kBase, work.path(), "minus", "--set measurements[0].sigma=" + row.at("minus_value"));
  const RunOutput plus = run_pntfuse(kBase, work.path(), "plus", "--set measurements[0].sigma=" + row.at("plus_value"));
  EXPECT_NEAR(std::stod(row.at("minus_value")), 0.03 * 0.95, 1e-15);
  const double h_minus = 3 * std::hypot(minus.covariance.col("ins.pos_n").back(), minus.covariance.col("ins.pos_e").back());
  const double h_plus = 3 * std::hypot(plus.covariance.col("ins.pos_n").back(), plus.covariance.col("ins.pos_e").back());
  const double hand = (h_plus - h_minus) / (std::log(1.05) - std::log(0.95));
  EXPECT_GT(hand, 0.0);  // a worse LiDAR, a larger error
  EXPECT_NEAR(std::stod(row.at("d_metric_d_ln_p")), hand, 1e-5 * std::abs(hand));
}

TEST(Study, DerivedColumnsOfAPlainRun) {
  pntfuse::test::TempDir work;
  const RunOutput run = run_pntfuse(
      kBase, work.path(), "derived",
      "--set 'output.derived=[along_track_position, cross_track_position, horizontal_position, along_track_velocity]'");
  const Table derived = read_csv(run.dir / "derived.csv");
  ASSERT_EQ(derived.rows(), run.covariance.rows());
  for (std::size_t r = 0; r < derived.rows(); ++r) {
    const double h = std::hypot(run.covariance.col("ins.pos_n")[r], run.covariance.col("ins.pos_e")[r]);
    EXPECT_NEAR(derived.col("horizontal_position")[r], h, 1e-8 * h);
    const double a = derived.col("along_track_position")[r], c = derived.col("cross_track_position")[r];
    EXPECT_NEAR(a * a + c * c, h * h, 1e-7 * h * h + 1e-30);
  }
  // The figure eight turns: the split between along and cross track changes along the way.
  const auto& along = derived.col("along_track_position");
  const auto& cross = derived.col("cross_track_position");
  bool along_larger = false, cross_larger = false;
  for (std::size_t r = 10; r < derived.rows(); ++r) {
    along_larger = along_larger || along[r] > 1.05 * cross[r];
    cross_larger = cross_larger || cross[r] > 1.05 * along[r];
  }
  EXPECT_TRUE(along_larger && cross_larger);

  const auto bad = pntfuse("validate '" + kBase.string() + "' --set 'output.derived=[along_track_postion]'", work.path());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("output.derived[0]: unknown quantity 'along_track_postion' (did you mean 'along_track_position'?)"),
            std::string::npos)
      << bad.err;
}

TEST(Study, MonteCarloCasesEqualSingleMonteCarloRuns) {
  pntfuse::test::TempDir work;
  const fs::path study = work.path() / "mc.yaml";
  std::ofstream(study) << "name: mc\nbase: " << (kConfigs / "figure8_doppler_lidar_mc.yaml").string() << R"(
set: {monte_carlo.runs: 12, monte_carlo.saved_runs: 0}
vary:
  - key: measurements[doppler_lidar].sigma
    values: [0.03, 0.1]
metrics:
  - {name: horiz_end, quantity: horizontal_position, at: end}
  - {name: horiz_end_filter, quantity: horizontal_position, at: end, source: filter}
)";
  const auto one = pntfuse("study '" + study.string() + "' -o j1 -j 1 -q", work.path());
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two = pntfuse("study '" + study.string() + "' -o j2 -j 2 -q", work.path());
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(pntfuse::test::read_text(work.path() / "j1" / "study.csv"), pntfuse::test::read_text(work.path() / "j2" / "study.csv"));
  EXPECT_FALSE(fs::exists(work.path() / "j1" / "cases" / "001" / "monte_carlo.csv"));  // off for Monte Carlo
  const auto rows = read_rows(work.path() / "j1" / "study.csv");
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& row : rows) {
    const RunOutput single = run_pntfuse(kConfigs / "figure8_doppler_lidar_mc.yaml", work.path(), "mc" + row.at("case"),
                                         "-j 2 --set monte_carlo.runs=12 --set monte_carlo.saved_runs=0 "
                                         "--set measurements[0].sigma=" + row.at("measurements[doppler_lidar].sigma"));
    const Table mc = read_csv(single.dir / "monte_carlo.csv");
    const double ensemble = std::hypot(mc.col("ins.pos_n.std").back(), mc.col("ins.pos_e.std").back());
    const double filter = std::hypot(mc.col("ins.pos_n.sigma").back(), mc.col("ins.pos_e.sigma").back());
    EXPECT_NEAR(std::stod(row.at("horiz_end")), ensemble, 1e-8 * ensemble);
    EXPECT_NEAR(std::stod(row.at("horiz_end_filter")), filter, 1e-8 * filter);
  }
}

// A whole PNG of the study figures' size (PlotOptions' default) with content drawn in it.
void expect_drawn_png(const fs::path& file) {
  const report_test::PngInfo png = report_test::png_info(file);
  EXPECT_TRUE(png.signature_ok && png.iend) << file;
  EXPECT_EQ(png.width, 1200u) << file;
  EXPECT_EQ(png.height, 900u) << file;
  EXPECT_GT(png.ink, 0.02) << file;  // axes, labels and the drawn metric
}

// study.html embeds every figure of plots/ (as a PNG data URI under the figure's file stem).
void expect_html_embeds_every_figure(const fs::path& out) {
  const std::string html = pntfuse::test::read_text(out / "study.html");
  std::size_t images = 0, figures = 0;
  for (std::size_t at = html.find("data:image/png;base64,"); at != std::string::npos; at = html.find("data:image/png;base64,", at + 1))
    ++images;
  for (const auto& entry : fs::directory_iterator(out / "plots")) {
    ++figures;
    EXPECT_NE(html.find("<figure id=\"" + entry.path().stem().string() + "\">"), std::string::npos) << entry.path();
  }
  EXPECT_EQ(images, figures);
}

TEST(Study, PlotsMetricVsNumericKeyAndTornadoInStudyHtml) {
  pntfuse::test::TempDir work;
  const fs::path study = write_study(work.path(), "plots", R"(vary:
  - key: measurements[doppler_lidar].sigma
    range: {from: 0.01, to: 0.3, steps: 4, log: true}
  - key: state_blocks[ins].imu
    values: [hg9900, hg1700]
metrics:
  - {name: horiz_3s_max, quantity: horizontal_position, max_between: [0, end], scale: 3}
requirements:
  - {metric: horiz_3s_max, max: 5}
sensitivity:
  keys:
    - measurements[doppler_lidar].sigma
    - state_blocks[ins].initial_sigma.velocity
)");
  const auto r = pntfuse("study '" + study.string() + "' -o out -q", work.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path plots = work.path() / "out" / "plots";
  const fs::path vs_key = plots / "study_horiz_3s_max_vs_measurements_doppler_lidar__sigma.png";
  const fs::path tornado = plots / "study_sensitivity_horiz_3s_max.png";
  ASSERT_TRUE(fs::exists(vs_key));
  ASSERT_TRUE(fs::exists(tornado));
  expect_drawn_png(vs_key);
  expect_drawn_png(tornado);
  EXPECT_FALSE(fs::exists(plots / "study_horiz_3s_max_vs_state_blocks_ins__imu.png"));  // not numeric
  const std::string html = pntfuse::test::read_text(work.path() / "out" / "study.html");
  std::size_t images = 0;
  for (std::size_t at = html.find("data:image/png;base64,"); at != std::string::npos; at = html.find("data:image/png;base64,", at + 1))
    ++images;
  EXPECT_EQ(images, 2u);
  EXPECT_NE(html.find("<td>state_blocks[ins].initial_sigma.velocity</td><td>[3.0e-4, 3.0e-4, 3.0e-4]</td>"),
            std::string::npos);  // a quoted list cell of sensitivity.csv read back whole

  fs::remove_all(plots);
  const auto again = pntfuse("plot out -q", work.path());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_TRUE(fs::exists(vs_key));
  EXPECT_TRUE(fs::exists(tornado));
}

TEST(Study, PlotsAHeatmapPerPairOfNumericKeysWithAPanelPerOtherKey) {
  pntfuse::test::TempDir work;
  const fs::path study = write_study(work.path(), "heatmap", R"(vary:
  - key: state_blocks[ins].imu
    values: [hg1700, hg9900]
  - key: measurements[doppler_lidar].sigma
    range: {from: 0.01, to: 0.3, steps: 3, log: true}
  - key: measurements[baro].sigma
    values: [0.5, 2.0]
metrics: [{name: horiz_3s_max, quantity: horizontal_position, max_between: [0, end], scale: 3}]
requirements: [{metric: horiz_3s_max, max: 5}]
)");
  const auto r = pntfuse("study '" + study.string() + "' -o out -q", work.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // no warnings either
  const fs::path plots = work.path() / "out" / "plots";
  const fs::path heatmap =
      plots / "study_horiz_3s_max_over_measurements_doppler_lidar__sigma_and_measurements_baro__sigma.png";
  ASSERT_TRUE(fs::exists(heatmap));
  expect_drawn_png(heatmap);
  for (const char* key : {"measurements_doppler_lidar__sigma", "measurements_baro__sigma"})
    EXPECT_TRUE(fs::exists(plots / ("study_horiz_3s_max_vs_" + std::string(key) + ".png"))) << key;
  EXPECT_FALSE(fs::exists(plots / "study_horiz_3s_max_by_sensors.png"));
  expect_html_embeds_every_figure(work.path() / "out");

  // Zipped keys are no grid: no heatmap.
  const fs::path zipped = write_study(work.path(), "zipped", R"(combine: zip
vary:
  - key: measurements[doppler_lidar].sigma
    values: [0.01, 0.1]
  - key: measurements[baro].sigma
    values: [0.5, 2.0]
metrics:
  - {name: horiz_3s_max, quantity: horizontal_position, max_between: [0, end], scale: 3}
)");
  ASSERT_EQ(pntfuse("study '" + zipped.string() + "' -o zipped -q", work.path()).exit_code, 0);
  EXPECT_FALSE(fs::exists(work.path() / "zipped" / "plots" /
                          "study_horiz_3s_max_over_measurements_doppler_lidar__sigma_and_measurements_baro__sigma.png"));
}

TEST(Study, PlotsGroupedBarsPerSensorPairing) {
  pntfuse::test::TempDir work;
  const fs::path study = write_study(work.path(), "bars", R"(vary:
  - sensors:
      lidar: [doppler_lidar, baro]
      baro_only: [baro]
  - key: state_blocks[ins].imu
    values: [hg9900, hg1700]
metrics:
  - {name: horiz_3s_end, quantity: horizontal_position, at: end, scale: 3}
  - {name: tilt_d_end, quantity: ins.tilt_d, at: end}
requirements:
  - {metric: horiz_3s_end, max: 5}
)");
  const auto r = pntfuse("study '" + study.string() + "' -o out -q", work.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const fs::path plots = work.path() / "out" / "plots";
  for (const char* metric : {"horiz_3s_end", "tilt_d_end"}) {
    const fs::path bars = plots / ("study_" + std::string(metric) + "_by_sensors.png");
    ASSERT_TRUE(fs::exists(bars)) << bars;
    expect_drawn_png(bars);
  }
  expect_html_embeds_every_figure(work.path() / "out");
}

TEST(Study, AFailingCaseIsARowWithItsErrorNotTheEndOfTheStudy) {
  pntfuse::test::TempDir work;
  const fs::path study = write_study(work.path(), "fail", R"(vary:
  - key: state_blocks[ins].initial_sigma.velocity
    values: [1.0e+160, 3.0e-4]
metrics:
  - {name: horiz_end, quantity: horizontal_position, at: end}
)");
  const auto r = pntfuse("study '" + study.string() + "' -o out -q", work.path());
  EXPECT_EQ(r.exit_code, 1);  // a runtime failure, after writing everything
  const auto rows = read_rows(work.path() / "out" / "study.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("status"), "failed");
  EXPECT_EQ(rows[0].at("horiz_end"), "");
  EXPECT_NE(rows[0].at("error").find("non-finite"), std::string::npos);
  EXPECT_EQ(rows[1].at("status"), "ok");
  EXPECT_GT(std::stod(rows[1].at("horiz_end")), 0.0);
}

// Ctrl-C keeps the finished cases and marks the study partial; the next run runs only the rest
// and ends with the table of an uninterrupted run. Ottawa cases (a fraction of a second each) so
// that SIGINT, sent once the first case is recorded, lands while cases remain.
TEST(Study, SigintKeepsFinishedCasesAndTheNextRunRunsOnlyTheRest) {
  pntfuse::test::TempDir work;
  const fs::path study = work.path() / "ottawa.yaml";
  std::ofstream(study) << "name: ottawa\nbase: " << (kConfigs / "ottawa_magnav_lidar.yaml").string() << R"(
set: {error_budget: false}
vary:
  - key: measurements[doppler_lidar].sigma
    range: {from: 0.01, to: 1, steps: 12, log: true}
metrics:
  - {name: horiz_end, quantity: horizontal_position, at: end}
)";
  const std::string command = "'" + std::string(PNTFUSE_BINARY) + "' study '" + study.string() +
                              "' -o out -j 1 -q > run.out 2> run.err & echo $! > pid; wait $!; echo $? > rc";
  std::thread runner([&] { std::system(("cd '" + work.path().string() + "' && (" + command + ")").c_str()); });
  const fs::path first = work.path() / "out" / "cases" / "001" / "case.json";
  while (!fs::exists(first) && !fs::exists(work.path() / "rc")) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const int pid = std::stoi(pntfuse::test::read_text(work.path() / "pid"));
  ::kill(pid, SIGINT);
  runner.join();
  ASSERT_EQ(pntfuse::test::read_text(work.path() / "rc"), "130\n") << pntfuse::test::read_text(work.path() / "run.err");
  const std::string json = pntfuse::test::read_text(work.path() / "out" / "study.json");
  EXPECT_NE(json.find("\"partial\": true"), std::string::npos) << json;
  std::size_t finished = 0, not_run = 0;
  for (const auto& row : read_rows(work.path() / "out" / "study.csv")) {
    finished += row.at("status") == "ok";
    not_run += row.at("status") == "not_run";
  }
  ASSERT_GE(finished, 1u);
  ASSERT_GE(not_run, 1u);
  EXPECT_EQ(finished + not_run, 12u);

  const auto rest = pntfuse("study '" + study.string() + "' -o out -j 2", work.path());
  ASSERT_EQ(rest.exit_code, 0) << rest.err;
  EXPECT_NE(rest.out.find("12 cases (" + std::to_string(not_run) + " run, " + std::to_string(finished) + " reused"),
            std::string::npos)
      << rest.out;
  const auto fresh = pntfuse("study '" + study.string() + "' -o fresh -j 2", work.path());
  ASSERT_EQ(fresh.exit_code, 0) << fresh.err;
  EXPECT_EQ(pntfuse::test::read_text(work.path() / "out" / "study.csv"),
            pntfuse::test::read_text(work.path() / "fresh" / "study.csv"));
}

}  // namespace
}  // namespace pntfuse::e2e
