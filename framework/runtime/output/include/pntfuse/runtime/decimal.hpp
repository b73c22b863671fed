#pragma once
// Decimal formatting of doubles for the output files, byte-identical to printf's %.<p>g and to
// std::to_chars(..., std::chars_format::general, p), about 4x faster than the latter for
// p <= 15 (bench/output; a 3 h run with its error budget writes 2.8 million numbers).
#include <cstddef>

namespace pntfuse::runtime {

// Writes `value` with `precision` significant digits (1..17) in %g style into buf, which must
// hold at least 32 chars (it may write any of them, past the result too); returns one past the
// last char of the result (no terminating NUL).
char* format_general(double value, int precision, char* buf);

}  // namespace pntfuse::runtime
