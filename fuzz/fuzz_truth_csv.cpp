// Fuzz target: the truth CSV reader (docs/scenario.md "Truth CSV"), from the file's text, then
// one interpolation in the middle of the span. Bad input must be a ConfigError.
#include <pntfuse/runtime/trajectory.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const pntfuse::runtime::Trajectory truth = pntfuse::runtime::Trajectory::from_csv_text(text, "fuzz.csv");
    truth.at(0.5 * (truth.start_time_s() + truth.end_time_s()));
  } catch (const pntfuse::ConfigError&) {
  }
  return 0;
}
