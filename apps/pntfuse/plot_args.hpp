#pragma once
// Figure options shared by `pntfuse plot` and `pntfuse compare` (defined in cmd_plot.cpp).
#include "command.hpp"

#include <pntfuse/runtime/report.hpp>

#include <cstdio>
#include <vector>

namespace pntfuse::cli {

// --format png|svg, --width PX, --height PX, --no-html
std::vector<OptionSpec> plot_option_specs();
runtime::PlotOptions plot_options(const ParsedArgs& args);  // throws UsageError
extern const char* const kPlotOptionHelp;

// Runs `draw`; a ReportInputError becomes one "error:" line and exit code 2 (bad input);
// PlotError propagates to main (exit 1).
template <class F>
int report_exit_code(F&& draw) {
  try {
    draw();
  } catch (const runtime::ReportInputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}

}  // namespace pntfuse::cli
