// Numbers as text, written once: every message, report and file uses these.
#pragma once

#include <string>

namespace ancfit {

// The shortest text that reads back to the same double ("0.1", "6.4e+08");
// "nan", "inf", "-inf" for the non-finite values.
std::string format_number(double value);

// printf's "%.<digits>g": for reports and terminal lines.
std::string format_significant(double value, int digits);

// "%.17g": for files whose numbers must read back bit for bit.
std::string format_exact(double value);

}  // namespace ancfit
