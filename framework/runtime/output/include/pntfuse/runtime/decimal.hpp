#pragma once
// Decimal formatting of doubles for the output files, byte-identical to printf's %.<p>g and to
// std::to_chars(..., std::chars_format::general, p), about 4x faster for p <= 15 (a 3 h run
// writes millions of numbers).
#include <cstddef>

namespace pntfuse::runtime {

// Writes `value` with `precision` significant digits (1..17) in %g style into buf, which must
// hold at least 32 chars; returns one past the last char written (no terminating NUL).
char* format_general(double value, int precision, char* buf);

}  // namespace pntfuse::runtime
