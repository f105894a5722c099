// Particles from a CSV file: how users bring their own assemblies.
#pragma once

#include <dem/core/dimension.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace dem::io
{
  /// One row of a particle CSV file.
  template <int dim>
  struct ParticleRecord
  {
    Vector<dim>   position;
    double        radius;
    Vector<dim>   velocity = Vector<dim>::Zero();
    Rotation<dim> spin     = Rotation<dim>::Zero();
    std::string   material; ///< empty: the caller's default
    std::uint64_t id = 0;   ///< 0: not given
  };

  /**
   * Read particles from CSV. The first non-comment line names the columns, in any
   * order: x, y (, z in 3D), radius are required; vx, vy (, vz), spin (2D:
   * w; 3D: wx, wy, wz), material (a material name) and id are optional. Lines
   * starting with '#' are comments. Units: SI (m, m/s, rad/s). Throws
   * std::runtime_error naming the file, the line and the column at fault.
   */
  template <int dim>
  std::vector<ParticleRecord<dim>> read_particle_csv(const std::string &path);
} // namespace dem::io
