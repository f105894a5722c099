#include <dem/core/buffers.h>
#include <dem/core/deterministic_reduction.h>
#include <dem/search/neighbour_search.h>

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace dem
{
  namespace
  {
    /// Upper bound of cells per level relative to its particle count: a sparse
    /// assembly gets coarser cells rather than a huge, mostly empty grid.
    constexpr std::size_t max_cells_per_particle = 8;
    constexpr std::size_t min_cell_budget        = 4096;
  } // namespace

  template <int dim>
  std::array<long, dim> NeighbourSearch<dim>::cell_coordinates(const Level &level, const Vector<dim> &x) const
  {
    std::array<long, dim> c{};
    for (int d = 0; d < dim; ++d)
      c[d] = std::clamp(static_cast<long>(std::floor((x[d] - lower_[d]) / level.cell_size)), 0L,
                        level.n_cells[d] - 1);
    return c;
  }

  template <int dim>
  long NeighbourSearch<dim>::cell_of(const Level &level, const Vector<dim> &x) const
  {
    const auto c     = cell_coordinates(level, x);
    long       index = 0;
    for (int d = dim - 1; d >= 0; --d)
      index = index * level.n_cells[d] + c[d];
    return index;
  }

  template <int dim>
  void NeighbourSearch<dim>::build(const std::vector<Vector<dim>> &position,
                                   const std::vector<double> &radius, const double skin, PairIndex &pairs)
  {
    const std::size_t n = position.size();
    if (n >= std::numeric_limits<std::uint32_t>::max())
      throw std::length_error("NeighbourSearch: too many particles for 32-bit indices");
    pairs.row_start.assign(n + 1, 0);
    pairs.row_of.clear();
    pairs.column.clear();
    if (n == 0)
      {
        levels_.clear();
        return;
      }

    // Extent and size range.
    Vector<dim> lower = position[0], upper = position[0];
    double      r_min = radius[0], r_max = radius[0];
    for (std::size_t p = 1; p < n; ++p)
      {
        lower = lower.cwiseMin(position[p]);
        upper = upper.cwiseMax(position[p]);
        r_min = std::min(r_min, radius[p]);
        r_max = std::max(r_max, radius[p]);
      }
    lower_ = lower;

    // Levels by size.
    const double h0 = 2.0 * r_min + skin;
    level_of_.resize(n);
    std::vector<std::size_t> level_count;
    for (std::size_t p = 0; p < n; ++p)
      {
        std::uint8_t l = 0;
        double       h = h0;
        while (h < 2.0 * radius[p] + skin)
          {
            h *= 2.0;
            ++l;
          }
        level_of_[p] = l;
        if (level_count.size() <= l)
          level_count.resize(l + 1, 0);
        ++level_count[l];
      }
    levels_.resize(level_count.size());
    for (std::size_t l = 0; l < levels_.size(); ++l)
      {
        Level &level             = levels_[l];
        level.cell_size          = h0 * std::ldexp(1.0, static_cast<int>(l));
        const std::size_t budget = std::max(min_cell_budget, max_cells_per_particle * level_count[l]);
        for (;;)
          {
            // Counted in floating point: for a far-flung assembly the product
            // overflows 64 bits (and could wrap to a small number).
            double total = 1;
            for (int d = 0; d < dim; ++d)
              {
                level.n_cells[d] = static_cast<long>(std::floor((upper[d] - lower[d]) / level.cell_size)) + 1;
                total *= static_cast<double>(level.n_cells[d]);
              }
            if (total <= budget)
              break;
            level.cell_size *= 1.5;
          }
      }

    // Counting sort of each level's particles by cell.
    cell_index_.resize(n);
    for (auto &level : levels_)
      {
        std::size_t total = 1;
        for (int d = 0; d < dim; ++d)
          total *= static_cast<std::size_t>(level.n_cells[d]);
        level.cell_start.assign(total + 1, 0);
        level.particles.clear();
        level.max_radius = 0;
      }
    for (std::size_t p = 0; p < n; ++p)
      {
        Level &level   = levels_[level_of_[p]];
        cell_index_[p] = static_cast<std::uint32_t>(cell_of(level, position[p]));
        ++level.cell_start[cell_index_[p] + 1];
        level.max_radius = std::max(level.max_radius, radius[p]);
      }
    for (auto &level : levels_)
      {
        for (std::size_t c = 1; c < level.cell_start.size(); ++c)
          level.cell_start[c] += level.cell_start[c - 1];
        level.particles.resize(level.cell_start.back());
      }
    {
      std::vector<std::vector<std::uint32_t>> fill(levels_.size());
      for (std::size_t l = 0; l < levels_.size(); ++l)
        fill[l].assign(levels_[l].cell_start.begin(), levels_[l].cell_start.end() - 1);
      for (std::size_t p = 0; p < n; ++p)
        {
          const auto l                                    = level_of_[p];
          levels_[l].particles[fill[l][cell_index_[p]]++] = static_cast<std::uint32_t>(p);
        }
    }

    // Search. Pairs within a level, cell by cell: a particle's partners in
    // its own cell after it and in the forward half of the 3^dim - 1 cells
    // around (those after its cell in the grid's order), so that each pair
    // is met once (a level's cells are at least the reach of its pairs).
    // Pairs across levels: each particle looks for partners in every coarser
    // level, over the cells its reach covers. The pairs come out in an order
    // that depends on the threads, but the list made of them below (rows
    // sorted) does not. Each candidate is written after the finds so far,
    // which grow by it if it is a pair: no branch on a test whose outcome no
    // predictor guesses.
    std::vector<std::vector<std::uint32_t>> found_by_thread;
    // The forward half of the neighbour cells: offsets in {-1, 0, 1}^dim
    // whose last nonzero component (the slowest axis) is +1.
    constexpr int                                       n_forward_offsets = dim == 2 ? 4 : 13;
    std::array<std::array<int, dim>, n_forward_offsets> forward_offsets{};
    for (int code = 0, f = 0; code < (dim == 2 ? 9 : 27); ++code)
      {
        std::array<int, dim> o{};
        for (int d = 0, rest = code; d < dim; ++d, rest /= 3)
          o[d] = rest % 3 - 1;
        int lead = dim - 1;
        while (lead >= 0 && o[lead] == 0)
          --lead;
        if (lead >= 0 && o[lead] > 0)
          forward_offsets[f++] = o;
      }
#pragma omp parallel if (n > parallel_threshold)
    {
#pragma omp single
      found_by_thread.resize(omp_get_num_threads());
      std::vector<std::uint32_t> &found = found_by_thread[omp_get_thread_num()];
      std::size_t                 used  = 0;
      // Room for a share of the last build's pairs and a tenth more; then
      // room for `more` candidates after the finds, grown by a quarter at a
      // time.
      found.reserve(2 * (last_pairs_ + last_pairs_ / 10) / omp_get_num_threads() + 4096);
      const auto room = [&](const std::size_t more) {
        if (found.size() < used + 2 * more)
          {
            const std::size_t size = std::max(
                {found.capacity(), found.size() + found.size() / 4, used + 2 * more + 4096});
            found.reserve(size); // (resize alone would double the capacity)
            found.resize(size);
          }
      };
      // The candidates q of particle p (at x, radius rp) in [begin, end) of
      // a level's particles.
      const auto visit = [&](const std::uint32_t p, const Vector<dim> &x, const double rp, const Level &level,
                             const std::uint32_t begin, const std::uint32_t end) {
        room(end - begin);
        std::uint32_t *out = found.data();
        for (std::uint32_t k = begin; k < end; ++k)
          {
            const std::uint32_t q      = level.particles[k];
            const double        cutoff = rp + radius[q] + skin;
            const bool          hit    = (position[q] - x).squaredNorm() < cutoff * cutoff;
            out[used]                  = p;
            out[used + 1]              = q;
            used += 2 * static_cast<std::size_t>(hit);
          }
      };
      for (const Level &level : levels_)
        {
          if (level.particles.empty())
            continue;
          std::array<long, dim> stride{};
          stride[0] = 1;
          for (int d = 1; d < dim; ++d)
            stride[d] = stride[d - 1] * level.n_cells[d - 1];
          const long n_cells = static_cast<long>(level.cell_start.size()) - 1;
#pragma omp for schedule(dynamic, 64) nowait
          for (long cell = 0; cell < n_cells; ++cell)
            {
              const std::uint32_t first = level.cell_start[cell], last = level.cell_start[cell + 1];
              if (first == last)
                continue;
              std::array<long, dim> c{};
              for (int d = 0; d < dim; ++d)
                c[d] = (cell / stride[d]) % level.n_cells[d];
              std::array<long, n_forward_offsets> forward{};
              int                                 n_forward = 0;
              for (const auto &o : forward_offsets)
                {
                  long other  = 0;
                  bool inside = true;
                  for (int d = 0; d < dim; ++d)
                    {
                      const long cd = c[d] + o[d];
                      inside        = inside && cd >= 0 && cd < level.n_cells[d];
                      other += cd * stride[d];
                    }
                  if (inside)
                    forward[n_forward++] = other;
                }
              for (std::uint32_t k = first; k < last; ++k)
                {
                  const std::uint32_t p = level.particles[k];
                  visit(p, position[p], radius[p], level, k + 1, last);
                  for (int f = 0; f < n_forward; ++f)
                    visit(p, position[p], radius[p], level, level.cell_start[forward[f]],
                          level.cell_start[forward[f] + 1]);
                }
            }
        }
      // Across levels (none if there is one).
      for (std::size_t l = 0; l + 1 < levels_.size(); ++l)
        {
          const auto &own = levels_[l].particles;
#pragma omp for schedule(dynamic, 256) nowait
          for (std::size_t k = 0; k < own.size(); ++k)
            {
              const std::uint32_t p  = own[k];
              const Vector<dim>  &x  = position[p];
              const double        rp = radius[p];
              for (std::size_t m = l + 1; m < levels_.size(); ++m)
                {
                  const Level &level = levels_[m];
                  if (level.particles.empty())
                    continue;
                  const double          reach = rp + level.max_radius + skin;
                  std::array<long, dim> lo, hi;
                  for (int d = 0; d < dim; ++d)
                    {
                      lo[d] = std::max(0L, static_cast<long>(
                                               std::floor((x[d] - reach - lower_[d]) / level.cell_size)));
                      hi[d] = std::min(level.n_cells[d] - 1,
                                       static_cast<long>(
                                           std::floor((x[d] + reach - lower_[d]) / level.cell_size)));
                    }
                  const auto cells = [&](const long cell) {
                    visit(p, x, rp, level, level.cell_start[cell], level.cell_start[cell + 1]);
                  };
                  if constexpr (dim == 2)
                    {
                      for (long cy = lo[1]; cy <= hi[1]; ++cy)
                        for (long cx = lo[0]; cx <= hi[0]; ++cx)
                          cells(cy * level.n_cells[0] + cx);
                    }
                  else
                    {
                      for (long cz = lo[2]; cz <= hi[2]; ++cz)
                        for (long cy = lo[1]; cy <= hi[1]; ++cy)
                          for (long cx = lo[0]; cx <= hi[0]; ++cx)
                            cells((cz * level.n_cells[1] + cy) * level.n_cells[0] + cx);
                    }
                }
            }
        }
      found.resize(used); // (keeps the capacity)
    }

    // Rows by the smaller index, columns sorted: the list is ordered by (i, j).
    std::size_t n_found = 0;
    for (const auto &f : found_by_thread)
      n_found += f.size() / 2;
    last_pairs_ = n_found;
    resize_for_overwrite(pairs.column, n_found);
    resize_for_overwrite(pairs.row_of, n_found);
    for (const auto &f : found_by_thread)
      for (std::size_t k = 0; k < f.size(); k += 2)
        ++pairs.row_start[std::min(f[k], f[k + 1]) + 1];
    for (std::size_t i = 1; i <= n; ++i)
      pairs.row_start[i] += pairs.row_start[i - 1];
    {
      std::vector<std::uint32_t> fill(pairs.row_start.begin(), pairs.row_start.end() - 1);
      for (const auto &f : found_by_thread)
        for (std::size_t k = 0; k < f.size(); k += 2)
          {
            const std::uint32_t i   = std::min(f[k], f[k + 1]);
            const std::uint32_t j   = std::max(f[k], f[k + 1]);
            pairs.column[fill[i]++] = j;
          }
    }
#pragma omp parallel for schedule(dynamic, 256) if (n > parallel_threshold)
    for (std::size_t i = 0; i < n; ++i)
      {
        const auto first = pairs.column.begin() + pairs.row_start[i];
        const auto last  = pairs.column.begin() + pairs.row_start[i + 1];
        if (last - first > 16)
          std::sort(first, last);
        else // a few partners: by insertion
          for (auto it = first + (first != last); it < last; ++it)
            for (auto q = it; q > first && *(q - 1) > *q; --q)
              std::iter_swap(q - 1, q);
        for (std::uint32_t k = pairs.row_start[i]; k < pairs.row_start[i + 1]; ++k)
          pairs.row_of[k] = static_cast<std::uint32_t>(i);
      }
  }

  template <int dim>
  std::vector<std::uint32_t> NeighbourSearch<dim>::cell_order(const std::vector<Vector<dim>> &position,
                                                              const std::vector<double>      &radius,
                                                              const double                    skin)
  {
    const std::size_t          n = position.size();
    std::vector<std::uint32_t> order(n);
    if (n == 0)
      return order;
    NeighbourSearch<dim> grid;
    grid.lower_       = position[0];
    Vector<dim> upper = position[0];
    double      r_min = radius[0];
    double      r_max = radius[0];
    for (std::size_t p = 1; p < n; ++p)
      {
        grid.lower_ = grid.lower_.cwiseMin(position[p]);
        upper       = upper.cwiseMax(position[p]);
        r_min       = std::min(r_min, radius[p]);
        r_max       = std::max(r_max, radius[p]);
      }
    Level level;
    level.cell_size = 2.0 * r_min + skin;
    for (;;)
      {
        double cells = 1; // in floating point, as in build()
        for (int d = 0; d < dim; ++d)
          {
            level.n_cells[d] = static_cast<long>(std::floor((upper[d] - grid.lower_[d]) / level.cell_size)) +
                               1;
            cells *= static_cast<double>(level.n_cells[d]);
          }
        if (cells <= std::max(min_cell_budget, max_cells_per_particle * n))
          break;
        level.cell_size *= 1.5;
      }
    // Slabs across the axis with the most cells (the slab axis), each at
    // least as wide as the reach of a contact (2 r_max + skin): a particle's
    // partners then lie in its own slab or the next, and the pair kernel's
    // blocks (ContactList) can be one slab each. As many slabs as fit, from
    // 16 on a multiple of 4, so that the blocks split evenly between two or
    // four threads (ContactList::thread_shares). Inside a slab the
    // cells go in rows along the slab axis (the slab's width in cells), the
    // rows by the remaining axes, the one with fewer cells fastest: a
    // particle's partners in its slab lie a few rows ahead and stay in cache.
    int axis = 0;
    for (int d = 1; d < dim; ++d)
      if (level.n_cells[d] > level.n_cells[axis])
        axis = d;
    std::array<int, dim - 1> others{};
    for (int d = 0, o = 0; d < dim; ++d)
      if (d != axis)
        others[o++] = d;
    if constexpr (dim == 3)
      if (level.n_cells[others[0]] < level.n_cells[others[1]])
        std::swap(others[0], others[1]); // others[0] slower, others[1] fastest
    const double length = upper[axis] - grid.lower_[axis];
    // (No more slabs than cells along the axis: the grid's cell budget holds.)
    long n_slabs = static_cast<long>(
        std::min(std::floor(length / (2.0 * r_max + skin)), static_cast<double>(level.n_cells[axis])));
    n_slabs = std::max(1L, n_slabs);
    if (n_slabs >= 16)
      n_slabs -= n_slabs % 4;
    const double slab_width = length / static_cast<double>(n_slabs);
    const long   n_rows     = std::max(1L, static_cast<long>(std::ceil(slab_width / level.cell_size)));
    long         per_slab   = n_rows;
    for (const int d : others)
      per_slab *= level.n_cells[d];
    std::vector<std::uint32_t> start(static_cast<std::size_t>(n_slabs * per_slab) + 1, 0);
    std::vector<std::uint32_t> cell(n);
    for (std::size_t p = 0; p < n; ++p)
      {
        const auto   c      = grid.cell_coordinates(level, position[p]);
        const double along  = slab_width > 0 ? (position[p][axis] - grid.lower_[axis]) / slab_width : 0.0;
        const long   slab   = std::clamp(static_cast<long>(std::floor(along)), 0L, n_slabs - 1);
        const long   in_row = std::clamp(static_cast<long>(std::floor((along - static_cast<double>(slab)) *
                                                                      slab_width / level.cell_size)),
                                         0L, n_rows - 1);
        long         key    = slab;
        for (const int d : others)
          key = key * level.n_cells[d] + c[d];
        key     = key * n_rows + in_row;
        cell[p] = static_cast<std::uint32_t>(key);
        ++start[cell[p] + 1];
      }
    for (std::size_t c = 1; c < start.size(); ++c)
      start[c] += start[c - 1];
    for (std::size_t p = 0; p < n; ++p)
      order[start[cell[p]]++] = static_cast<std::uint32_t>(p);
    return order;
  }

  template <int dim>
  std::size_t NeighbourSearch<dim>::memory_bytes() const
  {
    std::size_t bytes = level_of_.capacity() + cell_index_.capacity() * 4;
    for (const auto &level : levels_)
      bytes += (level.cell_start.capacity() + level.particles.capacity()) * 4;
    return bytes;
  }

  template class NeighbourSearch<2>;
  template class NeighbourSearch<3>;
} // namespace dem
