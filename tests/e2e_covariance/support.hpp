#pragma once
// Running the pntfuse binary on a scenario and reading its outputs (CSV by column name,
// numbers out of summary.json).
#include "../loader/test_util.hpp"

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace pntfuse::e2e {

namespace fs = std::filesystem;

const fs::path kSourceDir = PNTFUSE_SOURCE_DIR;
const fs::path kConfigs = PNTFUSE_CONFIG_DIR;  // the build tree's copy, beside data/generated/

// A numeric CSV table: header names → columns.
struct Table {
  std::vector<std::string> header;
  std::map<std::string, std::vector<double>> columns;
  const std::vector<double>& col(const std::string& name) const;
  std::size_t rows() const { return columns.empty() ? 0 : columns.begin()->second.size(); }
  // Index of the row with t closest to t_s.
  std::size_t row_at(double t_s) const;
};
Table read_csv(const fs::path& file);

// The outputs of one `pntfuse run`.
struct RunOutput {
  fs::path dir;
  pntfuse::test::CommandResult command;
  Table covariance;
  std::string summary;
  // sqrt(σ_n² + σ_e²) of block `ins` per row.
  std::vector<double> horizontal_sigma() const;
  // summary.json: `"section": { ... "key": number ... }`.
  double summary_number(const std::string& section, const std::string& key) const;
};

// `pntfuse run scenario -o <work>/<name> --set output.plots=false <extra>`; fails the test
// (ADD_FAILURE) when the exit code is not 0.
RunOutput run_pntfuse(const fs::path& scenario, const fs::path& work, const std::string& name,
                const std::string& extra_args = "");

// Text lines of a file.
std::vector<std::string> read_lines(const fs::path& file);
void write_lines(const fs::path& file, const std::vector<std::string>& lines);

}  // namespace pntfuse::e2e
