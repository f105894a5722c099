// CSV tables more than one study writes.
#pragma once

#include <dem/core/dimension.h>

#include <sstream>
#include <string>
#include <vector>

namespace studies
{
  /// Every disc's start, radius and displacement under the comment line
  /// `comment`: x, y, radius, dx, dy and |d| [m].
  inline std::string displacement_rows(const std::string &comment, const std::vector<dem::Vector<2>> &start,
                                       const std::vector<double>         &radius,
                                       const std::vector<dem::Vector<2>> &displacement)
  {
    std::ostringstream o;
    o.precision(9);
    o << "# " << comment << "\nx [m],y [m],radius [m],dx [m],dy [m],displacement [m]\n";
    for (std::size_t i = 0; i < displacement.size(); ++i)
      o << start[i][0] << "," << start[i][1] << "," << radius[i] << "," << displacement[i][0] << ","
        << displacement[i][1] << "," << displacement[i].norm() << "\n";
    return o.str();
  }
} // namespace studies
