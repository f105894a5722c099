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
    std::uint64_t id   = 0; ///< 0: not given
    std::size_t   line = 0; ///< the line of the file it was read from
  };

  /**
   * Read particles from CSV. The first non-comment line names the columns, in any
   * order: x, y (, z in 3D), radius are required; vx, vy (, vz), spin (2D:
   * w; 3D: wx, wy, wz), material (a material name) and id are optional. Lines
   * starting with '#' are comments. Units: SI (m, m/s, rad/s). Numbers are
   * decimal (no hexadecimal, inf or nan) of magnitude at most 1e6; ids are
   * unique integers from 1 to 2^53; a row has no more cells than the header has
   * columns, and a header names each column once. Throws std::runtime_error
   * naming the file, the line and the column at fault.
   */
  template <int dim>
  std::vector<ParticleRecord<dim>> read_particle_csv(const std::string &path);

  /// A pair of records and the overlap of the two as a fraction of the smaller radius.
  struct RecordOverlap
  {
    std::size_t first = 0, second = 0; ///< indices into the records, first < second
    double      ratio = 0;
  };

  /**
   * The first record (in file order) that overlaps an earlier one by more than
   * `ratio` of the smaller radius, with the earliest such partner; `found` is
   * false if there is none. A cell grid: O(n) for radii of similar size.
   */
  template <int dim>
  bool find_overlap(const std::vector<ParticleRecord<dim>> &records, double ratio, RecordOverlap &found);
} // namespace dem::io
