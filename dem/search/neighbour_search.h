// Candidate pairs by a hierarchy of cell grids with a Verlet skin.
#pragma once

#include <dem/core/dimension.h>

#include <array>
#include <cstdint>
#include <vector>

namespace dem
{
  /**
   * A half neighbour list in compressed rows: pair k joins particle row_of[k]
   * (= i) and column[k] (= j) with i < j; the pairs of row i are
   * row_start[i]..row_start[i+1]-1, sorted by j. So the list is sorted by (i, j),
   * which is what the contact-history merge relies on.
   */
  struct PairIndex
  {
    std::vector<std::uint32_t> row_start;
    std::vector<std::uint32_t> row_of;
    std::vector<std::uint32_t> column;

    std::size_t n_pairs() const { return column.size(); }
  };

  /**
   * Finds every pair of particles whose gap is below the skin,
   * |x_i - x_j| < r_i + r_j + skin, in time linear in the number of particles
   * for any size distribution.
   *
   * A single cell grid sized for the largest particle degrades as (R_max/R_min)^dim
   * for wide gradings. Here particles are sorted into levels by size; level l has
   * cells of edge h_l = h_0 2^l with h_0 = 2 R_min + skin, and a particle lives in the
   * finest level whose cells are at least its diameter plus the skin. A particle
   * looks for partners in its own level (its own cell and half of the cells
   * around it, the other half looking for it) and in every coarser level (at
   * most 3^dim cells each), so each pair is found exactly once and the work per
   * particle is bounded by the number of levels.
   * (The idea of hierarchical grids: Ogarko and Luding, Comput. Phys. Commun. 183,
   * 2012.)
   */
  template <int dim>
  class NeighbourSearch
  {
  public:
    /// Build `pairs` for the given positions and radii.
    void build(const std::vector<Vector<dim>> &position, const std::vector<double> &radius, double skin,
               PairIndex &pairs);

    /// An ordering of the particles by cell of a grid of the smallest particles'
    /// size (for memory locality): order[k] is the index of the particle to put at k.
    static std::vector<std::uint32_t> cell_order(const std::vector<Vector<dim>> &position,
                                                 const std::vector<double> &radius, double skin);

    /// Number of levels of the last build.
    unsigned int n_levels() const { return static_cast<unsigned int>(levels_.size()); }

    /// Bytes held by the grids.
    std::size_t memory_bytes() const;

  private:
    struct Level
    {
      double                     cell_size  = 0;
      double                     max_radius = 0;
      std::array<long, dim>      n_cells{};
      std::vector<std::uint32_t> cell_start; // size n_cells + 1
      std::vector<std::uint32_t> particles;  // particle indices sorted by cell
    };

    /// The cell of x in each direction (clamped to the grid).
    std::array<long, dim> cell_coordinates(const Level &level, const Vector<dim> &x) const;
    /// The cell of x as one index, x fastest.
    long cell_of(const Level &level, const Vector<dim> &x) const;

    std::vector<Level>        levels_;
    std::vector<std::uint8_t> level_of_;
    Vector<dim>               lower_;
    // Scratch, kept to avoid allocation at each rebuild.
    std::vector<std::uint32_t> cell_index_;
    /// Pairs of the last build (the threads' arrays of finds are sized on it).
    std::size_t last_pairs_ = 0;
  };
} // namespace dem
