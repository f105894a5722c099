#include <studies/common/plot_script.h>
#include <studies/common/progress.h>

#include <cstdlib>
#include <fstream>
#include <iostream>

namespace studies
{
  namespace
  {
    /// s in single quotes for the shell.
    std::string quoted(const std::string &s)
    {
      std::string out = "'";
      for (const char c : s)
        out += c == '\'' ? std::string("'\\''") : std::string(1, c);
      return out + "'";
    }
  } // namespace

  bool run_plot_script(const std::string &script, const std::vector<std::string> &arguments)
  {
    const std::string python  = std::ifstream("/usr/bin/python3").good() ? "/usr/bin/python3" : "python3";
    std::string       command = python + " " + quoted(DEMFEM_SOURCE_DIR "/scripts/" + script);
    for (const auto &a : arguments)
      command += " " + quoted(a);
    if (quiet())
      command += " >/dev/null";
    if (std::system(command.c_str()) == 0)
      return true;
    std::cerr << "demfem: the figures could not be drawn (needs python3-matplotlib): " << command << "\n";
    return false;
  }
} // namespace studies
