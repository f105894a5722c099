// Small helpers for the summary.json files the studies write.
#pragma once

#include <dem/io/atomic_file.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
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

  /// The whole text of a file (a summary.json); empty where it cannot be read.
  inline std::string read_text(const std::string &path)
  {
    std::ifstream      in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  /// The number that follows the first `pattern` (e.g. "\n  \"key\": " for a
  /// top-level key) in a summary.json's text; NaN for null. `found` is false
  /// where the pattern is not there or no number follows it.
  inline double json_number_after(const std::string &json, const std::string &pattern, bool &found)
  {
    const auto at = json.find(pattern);
    found         = at != std::string::npos;
    if (!found)
      return std::nan("");
    const char *start = json.c_str() + at + pattern.size();
    if (json.compare(at + pattern.size(), 4, "null") == 0)
      return std::nan("");
    char        *end = nullptr;
    const double v   = std::strtod(start, &end);
    found            = end != start; // a string or an object: no number
    return found ? v : std::nan("");
  }

  /// The string (without escapes) that follows the first `pattern` and its
  /// opening quote in a summary.json's text; empty where there is none.
  inline std::string json_string_after(const std::string &json, const std::string &pattern)
  {
    const auto at = json.find(pattern + "\"");
    if (at == std::string::npos)
      return "";
    const auto from = at + pattern.size() + 1, to = json.find('"', from);
    return to == std::string::npos ? "" : json.substr(from, to - from);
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
