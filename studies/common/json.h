// Small helpers for the summary.json files the studies write.
#pragma once

#include <dem/io/atomic_file.h>

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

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

  /// A string as JSON, quoted, with quotes, backslashes and control
  /// characters escaped (a multi-line message stays one JSON string).
  inline std::string json_string(const std::string &text)
  {
    std::string s = "\"";
    for (const char c : text)
      if (c == '"' || c == '\\')
        s += std::string("\\") + c;
      else if (c == '\n')
        s += "\\n";
      else if (c == '\t')
        s += "\\t";
      else if (static_cast<unsigned char>(c) < 0x20)
        {
          char code[8];
          std::snprintf(code, sizeof code, "\\u%04x", static_cast<unsigned char>(c));
          s += code;
        }
      else
        s += c;
    return s + "\"";
  }

  /// Numbers as a JSON array, "[1, 2.5]".
  inline std::string json_numbers(const std::vector<double> &x)
  {
    std::string s = "[";
    for (std::size_t k = 0; k < x.size(); ++k)
      s += (k ? ", " : "") + json_number(x[k]);
    return s + "]";
  }

  /// The summary of a run that diverged: `out`/summary.json (atomically) names
  /// the study, the stage and the reason; the reason goes to stderr too.
  /// Returns the exit code of a diverged run, 2.
  inline int write_diverged_summary(const std::string &out, const std::string &study,
                                    const std::string &stage, const std::string &message,
                                    const double wall_clock)
  {
    std::ostringstream json;
    json << "{\n  \"study\": \"" << study << "\",\n  \"status\": \"diverged\",\n  \"stage\": \"" << stage
         << "\",\n  \"stop reason\": " << json_string(message)
         << ",\n  \"wall clock [s]\": " << json_number(wall_clock) << "\n}\n";
    dem::io::write_file_atomically(out + "/summary.json", json.str());
    std::cerr << "demfem: " << message << "\n";
    return 2;
  }
} // namespace studies
