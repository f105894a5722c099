#include <dem/generate/random_packing.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

namespace dem
{
  void RadiusDistribution::check() const
  {
    if (kind != Kind::gradation)
      {
        if (!(minimum > 0) || maximum < minimum)
          throw std::invalid_argument("radius distribution: need 0 < minimum <= maximum");
        return;
      }
    const auto &d = sieve_diameters, &p = passing_fractions;
    if (d.size() < 2 || d.size() != p.size())
      throw std::invalid_argument("gradation: give at least two sieve diameters and as many "
                                  "passing fractions");
    for (std::size_t k = 0; k < d.size(); ++k)
      {
        if (!(d[k] > 0) || (k > 0 && !(d[k] > d[k - 1])))
          throw std::invalid_argument("gradation: sieve diameters must be positive and increasing");
        if (p[k] < 0 || p[k] > 1 || (k > 0 && p[k] < p[k - 1]))
          throw std::invalid_argument("gradation: passing fractions must not decrease and lie in [0, 1]");
      }
    if (p.front() != 0 || p.back() != 1)
      throw std::invalid_argument("gradation: the passing fraction must go from 0 at the "
                                  "smallest sieve to 1 at the largest");
  }

  double RadiusDistribution::sample(RandomStream &random) const
  {
    if (kind == Kind::uniform)
      return random.uniform(minimum, maximum);
    if (kind == Kind::gradation)
      {
        // Number weight of bin k: its mass fraction over the mean r^dim of a
        // radius uniform in the bin, (b^(dim+1) - a^(dim+1)) / ((dim+1)(b - a)).
        const std::size_t   n = sieve_diameters.size();
        std::vector<double> weight(n - 1);
        double              total = 0;
        for (std::size_t k = 1; k < n; ++k)
          {
            const double a = 0.5 * sieve_diameters[k - 1], b = 0.5 * sieve_diameters[k];
            const double mean = (std::pow(b, dimension + 1) - std::pow(a, dimension + 1)) /
                                ((dimension + 1) * (b - a));
            weight[k - 1] = (passing_fractions[k] - passing_fractions[k - 1]) / mean;
            total += weight[k - 1];
          }
        double u = random.uniform() * total;
        for (std::size_t k = 1; k < n; ++k)
          {
            if (u < weight[k - 1] || k == n - 1)
              return random.uniform(0.5 * sieve_diameters[k - 1], 0.5 * sieve_diameters[k]);
            u -= weight[k - 1];
          }
      }
    // Truncated normal by rejection; the deck checks that [min, max] is not absurd.
    for (int attempt = 0; attempt < 1000; ++attempt)
      {
        const double r = mean + standard_deviation * random.normal();
        if (r >= minimum && r <= maximum)
          return r;
      }
    return std::clamp(mean, minimum, maximum);
  }

  RadiusDistribution::Kind RadiusDistribution::kind_from_string(const std::string &name)
  {
    if (name == "uniform")
      return Kind::uniform;
    if (name == "gaussian")
      return Kind::gaussian;
    if (name == "gradation")
      return Kind::gradation;
    throw std::invalid_argument("unknown radius distribution '" + name +
                                "' (expected uniform|gaussian|gradation)");
  }

  void check_particle_budget(const double count)
  {
    constexpr double bytes_per_particle = 2048;
    const double     pages              = static_cast<double>(sysconf(_SC_PHYS_PAGES));
    const double     page               = static_cast<double>(sysconf(_SC_PAGE_SIZE));
    const double     memory             = pages > 0 && page > 0 ? pages * page : 0;
    const double     limit = std::min(std::ldexp(1.0, 31), memory > 0 ? memory / bytes_per_particle : 1e300);
    if (!(count <= limit))
      {
        std::ostringstream text;
        text << std::setprecision(3) << "the generation would make about " << count << " particles (about "
             << count * bytes_per_particle / std::ldexp(1.0, 30) << " GiB at 2 kB each; this machine holds "
             << limit << ", " << memory / std::ldexp(1.0, 30)
             << " GiB): make the region smaller or the particles larger";
        throw ParticleBudgetError(text.str());
      }
  }

  namespace
  {
    /**
     * The particles placed so far on a cell grid with cells of the largest
     * diameter h over [lower, upper]: every particle that can overlap a new one
     * is in the 3^dim cells around it.
     */
    template <int dim>
    class PlacementGrid
    {
    public:
      PlacementGrid(const Vector<dim> &lower, const Vector<dim> &upper, const double h) : lower_(lower), h_(h)
      {
        // Cells larger than the largest diameter find the same neighbours: a box
        // far larger than its particles gets at most max_cells of them.
        constexpr double max_cells = 4e7;
        double           cells     = 1;
        for (int d = 0; d < dim; ++d)
          cells *= std::max(1.0, (upper[d] - lower[d]) / h);
        if (cells > max_cells)
          h_ = h * std::pow(cells / max_cells, 1.0 / dim) * (1 + 1e-9);
        long total = 1;
        for (int d = 0; d < dim; ++d)
          {
            n_cells_[d] = std::max(1L, static_cast<long>((upper[d] - lower[d]) / h_));
            total *= n_cells_[d];
          }
        cells_.resize(static_cast<std::size_t>(total));
      }

      void insert(const Vector<dim> &x, const std::uint32_t index)
      {
        cells_[linear(cell_of(x))].push_back(index);
      }

      /// True if free(q) holds for every particle q placed near x.
      template <typename Free>
      bool all_near(const Vector<dim> &x, Free free) const
      {
        const auto            c = cell_of(x);
        std::array<long, dim> o;
        for (int code = 0; code < (dim == 2 ? 9 : 27); ++code)
          {
            int  rest  = code;
            bool valid = true;
            for (int d = 0; d < dim; ++d)
              {
                o[d] = c[d] + rest % 3 - 1;
                rest /= 3;
                valid = valid && o[d] >= 0 && o[d] < n_cells_[d];
              }
            if (!valid)
              continue;
            for (const auto q : cells_[linear(o)])
              if (!free(q))
                return false;
          }
        return true;
      }

    private:
      std::array<long, dim> cell_of(const Vector<dim> &x) const
      {
        std::array<long, dim> c;
        for (int d = 0; d < dim; ++d)
          c[d] = std::clamp(static_cast<long>((x[d] - lower_[d]) / h_), 0L, n_cells_[d] - 1);
        return c;
      }

      long linear(const std::array<long, dim> &c) const
      {
        long index = 0;
        for (int d = dim - 1; d >= 0; --d)
          index = index * n_cells_[d] + c[d];
        return index;
      }

      Vector<dim>                             lower_;
      double                                  h_;
      std::array<long, dim>                   n_cells_;
      std::vector<std::vector<std::uint32_t>> cells_;
    };
  } // namespace

  template <int dim>
  std::vector<PlacedParticle<dim>>
  place_without_overlap(const std::size_t n, const RadiusDistribution &radii, const Vector<dim> &lower,
                        const Vector<dim> &upper, const std::uint64_t seed, const std::size_t max_attempts,
                        const std::function<bool(const Vector<dim> &, double)> &inside)
  {
    check_particle_budget(static_cast<double>(n));
    RandomStream        random(seed);
    std::vector<double> r(n);
    for (auto &x : r)
      x = radii.sample(random);
    std::sort(r.begin(), r.end(), std::greater<>());
    std::vector<PlacedParticle<dim>> placed;
    placed.reserve(n);
    if (n == 0)
      return placed;

    for (int d = 0; d < dim; ++d)
      if (!(upper[d] - lower[d] > 2.0 * r.front()))
        throw std::runtime_error("the generation box is smaller than the largest particle");
    PlacementGrid<dim> grid(lower, upper, 2.0 * r.front());
    for (std::size_t k = 0; k < n; ++k)
      {
        bool done = false;
        for (std::size_t attempt = 0; attempt < max_attempts && !done; ++attempt)
          {
            Vector<dim> x;
            for (int d = 0; d < dim; ++d)
              x[d] = random.uniform(lower[d] + r[k], upper[d] - r[k]);
            if (inside && !inside(x, r[k]))
              continue;
            const bool free = grid.all_near(x, [&](const std::uint32_t q) {
              const double reach = placed[q].radius + r[k];
              return (placed[q].centre - x).squaredNorm() >= reach * reach;
            });
            if (free)
              {
                grid.insert(x, static_cast<std::uint32_t>(placed.size()));
                placed.push_back({x, r[k]});
                done = true;
              }
          }
        if (!done)
          throw std::runtime_error("could not place particle " + std::to_string(k + 1) + " of " +
                                   std::to_string(n) + " without overlap after " +
                                   std::to_string(max_attempts) +
                                   " attempts: the box is too small for this many particles");
      }
    return placed;
  }

  template <int dim>
  std::vector<PlacedParticle<dim>>
  distribute_with_overlap(const double porosity, const RadiusDistribution &radii, const Vector<dim> &lower,
                          const Vector<dim> &upper, const std::uint64_t seed, const double max_overlap,
                          const std::function<bool(const Vector<dim> &, double)> &inside,
                          double                                                  region_volume)
  {
    if (!(porosity > 0 && porosity < 1))
      throw std::invalid_argument("the porosity of a distribution must lie in (0, 1)");
    if (region_volume <= 0)
      {
        region_volume = 1;
        for (int d = 0; d < dim; ++d)
          region_volume *= upper[d] - lower[d];
      }
    const double target = (1 - porosity) * region_volume;
    {
      // The expected count from radii of a stream of its own (the drawn ones
      // stay those of `seed`).
      RandomStream probe(seed ^ 0x9e3779b97f4a7c15ULL);
      double       mean = 0;
      for (int k = 0; k < 1000; ++k)
        mean += Dimension<dim>::volume(radii.sample(probe)) / 1000;
      check_particle_budget(mean > 0 ? target / mean : 1e300);
    }
    RandomStream random(seed);
    // Radii first (their total volume closest to the target), largest first.
    std::vector<double> r;
    double              solid = 0;
    for (;;)
      {
        const double x = radii.sample(random);
        const double v = Dimension<dim>::volume(x);
        if (solid + 0.5 * v > target)
          break;
        r.push_back(x);
        solid += v;
      }
    std::sort(r.begin(), r.end(), std::greater<>());
    std::vector<PlacedParticle<dim>> placed;
    if (r.empty())
      return placed;
    for (int d = 0; d < dim; ++d)
      if (!(upper[d] - lower[d] > 2 * r.front()))
        throw std::runtime_error("the distribution box is smaller than the largest particle");

    PlacementGrid<dim> grid(lower, upper, 2.0 * r.front());
    for (std::size_t k = 0; k < r.size(); ++k)
      {
        bool done = false;
        for (int attempt = 0; attempt < 100000 && !done; ++attempt)
          {
            Vector<dim> x;
            for (int d = 0; d < dim; ++d)
              x[d] = random.uniform(lower[d] + r[k], upper[d] - r[k]);
            if (inside && !inside(x, r[k]))
              continue;
            // Overlap r_q + r_k - distance at most max_overlap x r_k (r_k <= r_q).
            const bool ok = grid.all_near(x, [&](const std::uint32_t q) {
              const double reach = placed[q].radius + r[k] - max_overlap * r[k];
              return !(reach > 0 && (placed[q].centre - x).squaredNorm() < reach * reach);
            });
            if (ok)
              {
                grid.insert(x, static_cast<std::uint32_t>(placed.size()));
                placed.push_back({x, r[k]});
                done = true;
              }
          }
        if (!done)
          throw std::runtime_error("could not distribute particle " + std::to_string(k + 1) + " of " +
                                   std::to_string(r.size()) +
                                   " within the overlap limit: "
                                   "the porosity is too low for the limit");
      }
    return placed;
  }

  template std::vector<PlacedParticle<2>>
  distribute_with_overlap<2>(double, const RadiusDistribution &, const Vector<2> &, const Vector<2> &,
                             std::uint64_t, double, const std::function<bool(const Vector<2> &, double)> &,
                             double);
  template std::vector<PlacedParticle<3>>
  distribute_with_overlap<3>(double, const RadiusDistribution &, const Vector<3> &, const Vector<3> &,
                             std::uint64_t, double, const std::function<bool(const Vector<3> &, double)> &,
                             double);

  template std::vector<PlacedParticle<2>>
  place_without_overlap<2>(std::size_t, const RadiusDistribution &, const Vector<2> &, const Vector<2> &,
                           std::uint64_t, std::size_t,
                           const std::function<bool(const Vector<2> &, double)> &);
  template std::vector<PlacedParticle<3>>
  place_without_overlap<3>(std::size_t, const RadiusDistribution &, const Vector<3> &, const Vector<3> &,
                           std::uint64_t, std::size_t,
                           const std::function<bool(const Vector<3> &, double)> &);
} // namespace dem
