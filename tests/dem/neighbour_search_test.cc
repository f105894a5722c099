// Tests of dem/search/neighbour_search.h: the hierarchical-grid search finds
// exactly the pairs of a brute-force O(N^2) search, for narrow and wide size
// distributions, dense and sparse assemblies, and assemblies that fit no
// regular lattice; the pair index is sorted and consistent; cell_order() is a
// permutation. In 2D and 3D.
#include <dem/search/neighbour_search.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

using namespace dem;

namespace
{
  template <typename Dim>
  class NeighbourSearchTest : public ::testing::Test
  {
  };
  using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
  TYPED_TEST_SUITE(NeighbourSearchTest, Dimensions);

  template <int dim>
  struct Assembly
  {
    std::vector<Vector<dim>> position;
    std::vector<double>      radius;

    void add(const Vector<dim> &x, const double r)
    {
      position.push_back(x);
      radius.push_back(r);
    }
  };

  double uniform(std::mt19937 &rng, const double lo, const double hi)
  {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  }

  /// Radius log-uniform in [r_min, ratio r_min] (ratio 1: all equal).
  double log_uniform_radius(std::mt19937 &rng, const double r_min, const double ratio)
  {
    return ratio == 1.0 ? r_min : r_min * std::exp(uniform(rng, 0.0, std::log(ratio)));
  }

  template <int dim>
  Vector<dim> random_point(std::mt19937 &rng, const Vector<dim> &lower, const Vector<dim> &upper)
  {
    Vector<dim> x;
    for (int d = 0; d < dim; ++d)
      x[d] = uniform(rng, lower[d], upper[d]);
    return x;
  }

  /// n particles with log-uniform radii, centres uniform in a cube [0, L]^dim
  /// sized so that the solid fraction (overlaps counted twice) is `fraction`.
  template <int dim>
  Assembly<dim> random_assembly(std::mt19937 &rng, const std::size_t n, const double r_min,
                                const double ratio, const double fraction)
  {
    Assembly<dim> a;
    double        volume = 0;
    for (std::size_t p = 0; p < n; ++p)
      {
        const double r = log_uniform_radius(rng, r_min, ratio);
        a.radius.push_back(r);
        volume += dim == 2 ? 3.14159265358979 * r * r : 4.18879020478639 * r * r * r;
      }
    const double side = std::pow(volume / fraction, 1.0 / dim);
    for (std::size_t p = 0; p < n; ++p)
      a.position.push_back(random_point<dim>(rng, Vector<dim>::Zero(), Vector<dim>::Constant(side)));
    return a;
  }

  using PairList = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

  /// The definition: every (i, j), i < j, with |x_i - x_j| < r_i + r_j + skin,
  /// in (i, j) order. The comparison is written in squared form, as the search
  /// does, so that a pair at the cut-off to the last bit is judged the same way.
  template <int dim>
  PairList brute_force_pairs(const Assembly<dim> &a, const double skin)
  {
    PairList          out;
    const std::size_t n = a.radius.size();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j)
        {
          const double cutoff = a.radius[i] + a.radius[j] + skin;
          if ((a.position[j] - a.position[i]).squaredNorm() < cutoff * cutoff)
            out.emplace_back(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j));
        }
    return out;
  }

  /// The index is a consistent compressed-row half list sorted by (i, j), i < j.
  void expect_consistent_index(const PairIndex &index, const std::size_t n)
  {
    ASSERT_EQ(index.row_start.size(), n + 1);
    ASSERT_EQ(index.row_of.size(), index.n_pairs());
    ASSERT_EQ(index.column.size(), index.n_pairs());
    EXPECT_EQ(index.row_start.front(), 0u);
    EXPECT_EQ(index.row_start.back(), index.n_pairs());
    for (std::size_t i = 0; i < n; ++i)
      {
        ASSERT_LE(index.row_start[i], index.row_start[i + 1]) << "row " << i;
        for (std::uint32_t k = index.row_start[i]; k < index.row_start[i + 1]; ++k)
          {
            ASSERT_EQ(index.row_of[k], i) << "pair " << k;
            ASSERT_GT(index.column[k], i) << "pair " << k;
            ASSERT_LT(index.column[k], n) << "pair " << k;
            if (k > index.row_start[i])
              {
                ASSERT_LT(index.column[k - 1], index.column[k]) << "row " << i << " not sorted";
              }
          }
      }
  }

  /// Build with `search` and compare with the brute force; returns the number of pairs.
  template <int dim>
  std::size_t expect_same_as_brute_force(NeighbourSearch<dim> &search, const Assembly<dim> &a,
                                         const double skin, const std::string &what)
  {
    SCOPED_TRACE(what);
    PairIndex index;
    search.build(a.position, a.radius, skin, index);
    expect_consistent_index(index, a.radius.size());
    PairList found;
    for (std::size_t k = 0; k < index.n_pairs(); ++k)
      found.emplace_back(index.row_of[k], index.column[k]);
    const PairList expected = brute_force_pairs(a, skin);
    EXPECT_EQ(found.size(), expected.size());
    // Name the first difference rather than dumping two long lists.
    const auto mismatch = std::mismatch(found.begin(), found.end(), expected.begin(), expected.end());
    if (mismatch.first != found.end() || mismatch.second != expected.end())
      {
        std::string msg = "first difference: search ";
        msg += mismatch.first == found.end() ? "(end)"
                                             : "(" + std::to_string(mismatch.first->first) + ", " +
                                                   std::to_string(mismatch.first->second) + ")";
        msg += ", brute force ";
        msg += mismatch.second == expected.end() ? "(end)"
                                                 : "(" + std::to_string(mismatch.second->first) + ", " +
                                                       std::to_string(mismatch.second->second) + ")";
        ADD_FAILURE() << msg;
      }
    return expected.size();
  }

  /// Levels of the hierarchy (NeighbourSearch's documentation): level l has
  /// cells h_0 2^l, h_0 = 2 R_min + skin, and holds the particles with
  /// 2 R + skin <= h_l; so there are L + 1 levels with L the smallest integer such
  /// that h_0 2^L >= 2 R_max + skin.
  template <int dim>
  unsigned int expected_levels(const Assembly<dim> &a, const double skin)
  {
    const double r_min = *std::min_element(a.radius.begin(), a.radius.end());
    const double r_max = *std::max_element(a.radius.begin(), a.radius.end());
    unsigned int l     = 0;
    for (double h = 2 * r_min + skin; h < 2 * r_max + skin; h *= 2)
      ++l;
    return l + 1;
  }

  /// order is a permutation of 0..n-1.
  void expect_permutation(const std::vector<std::uint32_t> &order, const std::size_t n)
  {
    ASSERT_EQ(order.size(), n);
    std::vector<std::uint8_t> seen(n, 0);
    for (const auto k : order)
      {
        ASSERT_LT(k, n);
        ASSERT_EQ(seen[k], 0) << "index " << k << " appears twice";
        seen[k] = 1;
      }
  }
} // namespace

// Uniform radii and log-uniform radii over a ratio of 10 and 20, 3000
// particles each, in a dense assembly (solid fraction 0.6, counting overlaps)
// and a sparse one (0.02: most particles have no neighbour). One search
// object serves every case, so its reused scratch is exercised too.
TYPED_TEST(NeighbourSearchTest, FindsTheBruteForcePairsForUniformAndWideGradings)
{
  constexpr int        dim = TypeParam::value;
  std::mt19937         rng(20240611);
  NeighbourSearch<dim> search;
  const double         r_min = 1e-3;
  for (const double ratio : {1.0, 10.0, 20.0})
    for (const double fraction : {0.6, 0.02})
      {
        const std::size_t n       = 3000;
        const auto        a       = random_assembly<dim>(rng, n, r_min, ratio, fraction);
        const double      skin    = 0.5 * r_min;
        const std::size_t n_pairs = expect_same_as_brute_force(search, a, skin,
                                                               "ratio " + std::to_string(ratio) +
                                                                   ", fraction " + std::to_string(fraction));
        // The cases are not trivial: the dense ones have about one to four pairs
        // per particle (measured: 2922 to 12666), the sparse ones 99 to 432 in
        // all, and the wide gradings use 5 and 6 levels.
        if (fraction > 0.1)
          EXPECT_GT(n_pairs, n / 2);
        else
          EXPECT_GT(n_pairs, 0u);
        EXPECT_EQ(search.n_levels(), expected_levels(a, skin));
        EXPECT_EQ(search.n_levels(), ratio == 1.0 ? 1u : ratio == 10.0 ? 5u : 6u);
        expect_permutation(NeighbourSearch<dim>::cell_order(a.position, a.radius, skin), n);
      }
}

// A zero skin and a skin larger than the particles: the cut-off is
// r_i + r_j + skin in both.
TYPED_TEST(NeighbourSearchTest, FindsTheBruteForcePairsForZeroAndLargeSkin)
{
  constexpr int        dim = TypeParam::value;
  std::mt19937         rng(7);
  NeighbourSearch<dim> search;
  const auto           a = random_assembly<dim>(rng, 2000, 1e-3, 10.0, 0.3);
  for (const double skin : {0.0, 5e-3})
    expect_same_as_brute_force(search, a, skin, "skin " + std::to_string(skin));
}

// Particles clustered in one corner of a big box: a dense cluster of 2000 and a
// few particles scattered over a box 1000 times wider, so that the grid of the
// bounding box would need ~4e8 (2D) and ~1e13 (3D) cells at the particle size
// and the cell budget must coarsen it.
TYPED_TEST(NeighbourSearchTest, FindsTheBruteForcePairsForAClusterInACornerOfABigBox)
{
  constexpr int        dim = TypeParam::value;
  std::mt19937         rng(99);
  NeighbourSearch<dim> search;
  const double         r_min = 1e-3;
  auto                 a     = random_assembly<dim>(rng, 2000, r_min, 3.0, 0.5);
  double               side  = 0;
  for (const auto &x : a.position)
    side = std::max(side, x.maxCoeff());
  for (int p = 0; p < 20; ++p)
    a.add(random_point<dim>(rng, Vector<dim>::Zero(), Vector<dim>::Constant(1000 * side)),
          log_uniform_radius(rng, r_min, 3.0));
  // And a pair of touching particles at the far corner.
  a.add(Vector<dim>::Constant(1000 * side), r_min);
  a.add(Vector<dim>::Constant(1000 * side + r_min), r_min);
  expect_same_as_brute_force(search, a, 0.5 * r_min, "cluster in a corner");
  expect_permutation(NeighbourSearch<dim>::cell_order(a.position, a.radius, 0.5 * r_min), a.radius.size());
}

// One particle with a radius of a fifth of the box (about 8 (3D) and 34 (2D)
// times the smallest) in the middle of a dense assembly of small ones, and
// another large one at a corner: every small particle they overlap must be
// found, once.
TYPED_TEST(NeighbourSearchTest, FindsTheBruteForcePairsAroundASingleHugeParticle)
{
  constexpr int        dim = TypeParam::value;
  std::mt19937         rng(5);
  NeighbourSearch<dim> search;
  const double         r_min = 1e-3;
  auto                 a     = random_assembly<dim>(rng, 3000, r_min, 1.5, 0.5);
  double               side  = 0;
  for (const auto &x : a.position)
    side = std::max(side, x.maxCoeff());
  // First, last and middle index: the huge one is row and column of its pairs.
  a.position.insert(a.position.begin(), Vector<dim>::Constant(0.5 * side));
  a.radius.insert(a.radius.begin(), 0.2 * side);
  a.add(Vector<dim>::Constant(side), 0.1 * side);
  const std::size_t n_pairs = expect_same_as_brute_force(search, a, 0.5 * r_min, "huge particle");
  EXPECT_GT(n_pairs, 3000u);
  EXPECT_EQ(search.n_levels(), expected_levels(a, 0.5 * r_min));
  EXPECT_GE(search.n_levels(), 4u);
  expect_permutation(NeighbourSearch<dim>::cell_order(a.position, a.radius, 0.5 * r_min), a.radius.size());
}

// A particle that escaped far from the assembly (10 km away, as a diverging run
// or a missing wall leaves one): the grid over the bounding box would have more
// cells than a 64-bit count holds at the particle size.
TYPED_TEST(NeighbourSearchTest, FindsTheBruteForcePairsWithAParticleFarAway)
{
  constexpr int        dim = TypeParam::value;
  std::mt19937         rng(11);
  NeighbourSearch<dim> search;
  auto                 a = random_assembly<dim>(rng, 1000, 1e-3, 2.0, 0.5);
  a.add(Vector<dim>::Constant(1e4), 1e-3);
  expect_same_as_brute_force(search, a, 0.5e-3, "particle far away");
  expect_permutation(NeighbourSearch<dim>::cell_order(a.position, a.radius, 0.5e-3), a.radius.size());
}

// A far-flung assembly whose grid, at the particle size, would have 2^64 (2D)
// or 2^66 (3D) cells: radii 2^-11 m and skin 2^-10 m make cells of exactly
// 2^-9 m, and a particle (2^32 - 1) or (2^22 - 1) cells away along each axis
// (8 km in 3D) makes 2^32 or 2^22 cells per axis. The count must not wrap
// around 64 bits (to 0, which would pass the cell budget and give a grid of
// one cell to index out of bounds).
TYPED_TEST(NeighbourSearchTest, FindsTheBruteForcePairsWhenTheCellCountOverflows)
{
  constexpr int        dim = TypeParam::value;
  NeighbourSearch<dim> search;
  Assembly<dim>        a;
  const double         r = std::ldexp(1.0, -11), skin = std::ldexp(1.0, -10);
  const double         cells_per_axis = std::ldexp(1.0, dim == 2 ? 32 : 22);
  a.add(Vector<dim>::Zero(), r);
  a.add(Vector<dim>::Constant(0.5 * r), r);
  a.add(Vector<dim>::Constant((cells_per_axis - 1) * std::ldexp(1.0, -9)), r);
  EXPECT_EQ(expect_same_as_brute_force(search, a, skin, "2^64 cells"), 1u);
  expect_permutation(NeighbourSearch<dim>::cell_order(a.position, a.radius, skin), 3);
}

// Degenerate inputs: no particle, one particle, all at one point.
TYPED_TEST(NeighbourSearchTest, HandlesEmptySingleAndCoincidentAssemblies)
{
  constexpr int        dim = TypeParam::value;
  NeighbourSearch<dim> search;
  Assembly<dim>        a;
  expect_same_as_brute_force(search, a, 1e-4, "empty");
  expect_permutation(NeighbourSearch<dim>::cell_order(a.position, a.radius, 1e-4), 0);
  a.add(Vector<dim>::Zero(), 1e-3);
  expect_same_as_brute_force(search, a, 1e-4, "one particle");
  for (int p = 0; p < 10; ++p)
    a.add(Vector<dim>::Zero(), 1e-3 * (1 + p));
  // 11 coincident centres: all 55 pairs.
  EXPECT_EQ(expect_same_as_brute_force(search, a, 1e-4, "coincident"), 55u);
  expect_permutation(NeighbourSearch<dim>::cell_order(a.position, a.radius, 1e-4), 11);
}
