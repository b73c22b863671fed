// Fuzz target: the scenario loader (docs/fuzzing.md). The input is a scenario's YAML text,
// optionally followed by NUL-separated --set overrides ("key.path=value"). Bad input must be a
// ConfigError (exit 2 in the host); any other exception, a crash, a sanitizer report, a hang or
// a large allocation is a finding.
#include <pntfuse/runtime/scenario.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t nul = input.find('\0', start);
    parts.push_back(input.substr(start, nul == std::string::npos ? std::string::npos : nul - start));
    if (nul == std::string::npos) break;
    start = nul + 1;
  }
  const std::string text = parts.front();
  const std::vector<std::string> overrides(parts.begin() + 1, parts.end());
  try {
    const pntfuse::runtime::Scenario s = pntfuse::runtime::load_scenario_text(text, "/fuzz/s.yaml", overrides);
    pntfuse::runtime::check_scenario_sizes(s, 3600.0);
    pntfuse::runtime::check_scenario_sizes(s, 1e9);
    pntfuse::runtime::reject_unknown_keys(*s.document);
  } catch (const pntfuse::ConfigError&) {
    // bad input, reported as one located error line
  }
  return 0;
}
