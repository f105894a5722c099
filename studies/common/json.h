// Small helpers for the summary.json files the studies write.
#pragma once

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

namespace studies
{
  /// A number as JSON: 10 significant digits, null for NaN and infinity.
  inline std::string json_number(const double x)
  {
    if (!std::isfinite(x))
      return "null";
    std::ostringstream s;
    s << std::setprecision(10) << x;
    return s.str();
  }
} // namespace studies
