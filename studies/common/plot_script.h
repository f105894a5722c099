// Figures are drawn by the Python scripts in scripts/ (matplotlib).
#pragma once

#include <string>
#include <vector>

namespace studies
{
  /// Run scripts/<script> with `arguments` under Debian's python3 (where
  /// python3-matplotlib lives, even if another python3 comes first on the PATH).
  /// A failure is reported on stderr and does not stop the study: its results
  /// are already written. Returns true if the figures were drawn.
  bool run_plot_script(const std::string &script, const std::vector<std::string> &arguments);
} // namespace studies
