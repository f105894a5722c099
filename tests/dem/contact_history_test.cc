// The shear history of the contacts (DESIGN.md section 2: arrays aligned with
// the neighbour list, carried across rebuilds by a merge on the sorted (i, j)
// pair) survives neighbour rebuilds and the reordering of the particle arrays,
// in 2D and 3D.
#include <dem/simulation.h>
#include <tests/dem/box_walls.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

using namespace dem;
using namespace dem::testing;

namespace
{
  template <typename Dim>
  class ContactHistory : public ::testing::Test
  {
  };
  using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
  TYPED_TEST_SUITE(ContactHistory, Dimensions);

  constexpr double radius  = 1e-3;
  constexpr double density = 2630;
  constexpr double g       = 9.81;

  /// Local index of each particle id.
  template <int dim>
  std::map<std::uint64_t, std::size_t> index_by_id(const ParticleStore<dim> &p)
  {
    std::map<std::uint64_t, std::size_t> m;
    for (std::size_t i = 0; i < p.size(); ++i)
      m[p.id[i]] = i;
    return m;
  }

  /**
   * A small pile pressed together by gravity in a box of walls: equal
   * particles stacked in close packing, a triangle of rows 7, 6, ..., 1 of discs
   * (28) in 2D, a square pyramid of layers 4x4, 3x3, 2x2, 1 of spheres (30) in 3D,
   * each resting in the pockets of the layer below, the bottom layer on the
   * floor between side walls that it touches. The particles are added in a
   * random order (so that the first reordering permutes them). They start just
   * touching and at rest, and settle under gravity: friction 0.5 everywhere,
   * contact dashpots at 5 % of critical, stiffness k = m g / (0.002 R) (the
   * weight alone compresses a contact by 0.2 % of R). The time step is fixed: an
   * automatic one is re-estimated at every rebuild, which alone would make runs
   * with different rebuilds differ.
   */
  template <int dim>
  Simulation<dim> make_pile(const double skin, const unsigned int reorder_interval)
  {
    SimulationSettings<dim> s;
    s.gravity[up<dim>] = -g;
    s.skin             = skin;
    s.reorder_interval = reorder_interval;
    const double mass  = density * Dimension<dim>::volume(radius);
    const double k     = mass * g / (0.002 * radius);
    s.time_step        = 0.1 * std::sqrt(mass / k);
    Simulation<dim> sim(s);
    sim.materials.push_back(linear_material(2 * k, 2 * k, 0.5, 0.05, density));

    const int                n_base = dim == 2 ? 7 : 4;
    std::vector<Vector<dim>> centres;
    // Layer l is offset by l R along the horizontal axes and raised by l times
    // sqrt(3) R (2D) or sqrt(2) R (3D), the height of a close-packed layer.
    const double rise = dim == 2 ? std::sqrt(3.0) * radius : std::sqrt(2.0) * radius;
    for (int l = 0; l < n_base; ++l)
      for (int a = 0; a < n_base - l; ++a)
        for (int b = 0; b < (dim == 2 ? 1 : n_base - l); ++b)
          {
            Vector<dim> x;
            x[0] = radius * (2 * a + l);
            if constexpr (dim == 3)
              x[1] = radius * (2 * b + l);
            x[up<dim>] = radius + l * rise;
            centres.push_back(x);
          }
    std::mt19937 rng(dim == 2 ? 314 : 2718);
    std::shuffle(centres.begin(), centres.end(), rng);
    for (std::size_t p = 0; p < centres.size(); ++p)
      sim.particles.add(centres[p], radius, density, 0, 100 + p);

    Vector<dim> lower = Vector<dim>::Constant(-radius), upper;
    upper             = Vector<dim>::Constant(radius * (2 * n_base - 1));
    lower[up<dim>]    = 0;
    upper[up<dim>]    = 2 * n_base * radius;
    sim.walls         = box_walls<dim>(lower, upper, 0, {"upper " + std::to_string(up<dim>)});
    sim.initialize();
    return sim;
  }

  /// Largest distance between the positions of the same id in two runs.
  template <int dim>
  double largest_position_difference(const Simulation<dim> &a, const Simulation<dim> &b)
  {
    const auto in_b = index_by_id(b.particles);
    double     diff = 0;
    for (std::size_t i = 0; i < a.particles.size(); ++i)
      {
        const std::size_t j = in_b.at(a.particles.id[i]);
        diff                = std::max(diff, (a.particles.position[i] - b.particles.position[j]).norm());
      }
    return diff;
  }

  /// The shear force of each touching contact, keyed by (id of the first
  /// particle, id of the second), as the force on the particle with the smaller id.
  template <int dim>
  std::map<std::pair<std::uint64_t, std::uint64_t>, Vector<dim>> shear_by_ids(const Simulation<dim> &sim)
  {
    std::map<std::pair<std::uint64_t, std::uint64_t>, Vector<dim>> m;
    const auto                                                    &c = sim.contacts();
    for (std::size_t k = 0; k < c.size(); ++k)
      if (c.touching[k])
        {
          const std::uint64_t a = sim.particles.id[c.pairs.row_of[k]];
          const std::uint64_t b = sim.particles.id[c.pairs.column[k]];
          // The history is the force on the pair's first particle.
          m[{std::min(a, b), std::max(a, b)}] = a < b ? c.shear_force[k] : Vector<dim>(-c.shear_force[k]);
        }
    return m;
  }
} // namespace

// The same pile run twice: (a) from step 500 on (when the contacts carry
// their settled shear forces), with a rebuild requested at the end of every
// step and the arrays reordered at every rebuild (reorder_interval = 1), and
// (b) with a skin larger than the pile, so that the list built at the start is
// never rebuilt. The first reordering of (a) turns the random order of the
// particles into cell order, so touching pairs swap ends (their history must
// change sign) and the particle-wall contacts change particle index; later
// ones change nothing, as the pile hardly moves. Both runs evaluate the same
// contacts with the same history, so the positions agree, but not bit for
// bit: a particle's contact forces are summed in the order of its pairs in the
// list, which changes with the ordering of the arrays (the pair forces
// themselves are reproduced exactly: a pair whose ends swap gets exactly the
// negated normal, relative velocity and history).
// Measured after 3000 steps (0.14 s; 53 (2D) and 88 (3D) touching contacts,
// particle and wall): the largest difference is 8e-17 m (2D) and 2e-17 m (3D);
// the bound is 1e-9 of the radius, 1e-12 m. Without the history (every shear
// force dropped at every step) the pile ends 9e-6 m (2D) and 3e-6 m (3D)
// away; with a history carried across the swap without its change of sign,
// 2e-6 m and 2e-7 m.
TYPED_TEST(ContactHistory, SurvivesRebuildsAndReorderingAtEveryStep)
{
  constexpr int     dim      = TypeParam::value;
  Simulation<dim>   rebuilt  = make_pile<dim>(0.5 * radius, 1);
  Simulation<dim>   constant = make_pile<dim>(1.0, 0);
  const std::size_t n_quiet = 500, n_steps = 3000;
  // The id of the first particle of each touching pair, by the pair's ids.
  using Orientation = std::map<std::pair<std::uint64_t, std::uint64_t>, std::uint64_t>;
  auto orientation  = [](const Simulation<dim> &sim) {
    Orientation o;
    const auto &c = sim.contacts();
    for (std::size_t k = 0; k < c.size(); ++k)
      if (c.touching[k])
        {
          const std::uint64_t a               = sim.particles.id[c.pairs.row_of[k]];
          const std::uint64_t b               = sim.particles.id[c.pairs.column[k]];
          o[{std::min(a, b), std::max(a, b)}] = a;
        }
    return o;
  };
  std::size_t n_reorders = 0, n_swapped = 0;
  Orientation last;
  rebuilt.add_hook(HookPoint::end_of_step, [&](Simulation<dim> &sim) {
    const Orientation now = orientation(sim);
    if (sim.n_steps() > n_quiet)
      {
        bool any = false;
        for (const auto &[key, first] : now)
          if (last.count(key) && last.at(key) != first)
            {
              ++n_swapped;
              any = true;
            }
        n_reorders += any;
      }
    last = now;
    if (sim.n_steps() >= n_quiet)
      sim.request_rebuild();
  });
  rebuilt.run(n_steps);
  constant.run(n_steps);

  // The runs are what they should be: one rebuilt at every step from step
  // n_quiet + 1 and reordered so that touching pairs swapped ends, the other
  // never rebuilt after the start; the pile has many touching, frictional
  // contacts.
  EXPECT_EQ(rebuilt.n_rebuilds(), 1 + n_steps - n_quiet);
  EXPECT_EQ(constant.n_rebuilds(), 1u);
  EXPECT_GE(n_reorders, 1u);
  EXPECT_GE(n_swapped, 10u); // measured: 12 (2D), 22 (3D)
  EXPECT_GT(rebuilt.n_touching(), rebuilt.particles.size());
  EXPECT_EQ(rebuilt.n_touching(), constant.n_touching());
  EXPECT_GT(rebuilt.energy().slip, 0.0);

  const double diff = largest_position_difference(rebuilt, constant);
  EXPECT_LT(diff, 1e-9 * radius);
  // Against the effect of the history: the same pile without it (every shear
  // force dropped before each force evaluation) ends elsewhere, so a lost or
  // wrongly carried history could not pass for rounding.
  Simulation<dim> forgetful = make_pile<dim>(1.0, 0);
  forgetful.add_hook(HookPoint::pre_force, [](Simulation<dim> &sim) {
    // No public way to drop the history: reach into the list (test only).
    auto &c = const_cast<ContactList<dim> &>(sim.contacts());
    for (auto &f : c.shear_force)
      f.setZero();
  });
  forgetful.run(n_steps);
  EXPECT_GT(largest_position_difference(forgetful, constant), 1e-6 * radius);
}

// One forced rebuild with reordering does not change the forces: two copies of
// the pile run 1500 steps with a skin (2 R) that needs no rebuild; one then
// rebuilds (and permutes its arrays, from random to cell order), the other
// does not; after the next step the force and moment on each particle
// and the shear history of each contact (matched by particle ids) agree to
// rounding (measured: up to 3.5e-15 of the largest force and 7e-15 of the
// largest moment; bound 1e-12), and so do the loads on the walls.
TYPED_TEST(ContactHistory, OneForcedRebuildLeavesTheForcesUnchanged)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> a   = make_pile<dim>(2 * radius, 1);
  Simulation<dim> b   = make_pile<dim>(2 * radius, 1);
  a.run(1500);
  b.run(1500);
  ASSERT_EQ(a.n_rebuilds(), b.n_rebuilds());
  const std::size_t n_rebuilds = a.n_rebuilds();
  const auto        ids_before = b.particles.id;
  b.request_rebuild();
  a.step();
  b.step();
  ASSERT_EQ(a.n_rebuilds(), n_rebuilds) << "choose a skin that needs no rebuild here";
  ASSERT_EQ(b.n_rebuilds(), n_rebuilds + 1);
  ASSERT_NE(b.particles.id, ids_before) << "the rebuild should have reordered the arrays";

  double f_max = 0, m_max = 0;
  for (std::size_t i = 0; i < a.particles.size(); ++i)
    {
      f_max = std::max(f_max, a.particles.force[i].norm());
      m_max = std::max(m_max, a.particles.moment[i].norm());
    }
  ASSERT_GT(f_max, 0.0);
  ASSERT_GT(m_max, 0.0);
  const auto in_b = index_by_id(b.particles);
  for (std::size_t i = 0; i < a.particles.size(); ++i)
    {
      const std::size_t j = in_b.at(a.particles.id[i]);
      EXPECT_LT((a.particles.force[i] - b.particles.force[j]).norm(), 1e-12 * f_max)
          << "particle id " << a.particles.id[i];
      EXPECT_LT((a.particles.moment[i] - b.particles.moment[j]).norm(), 1e-12 * m_max)
          << "particle id " << a.particles.id[i];
    }
  for (std::size_t w = 0; w < a.walls.size(); ++w)
    EXPECT_LT((a.walls[w].force - b.walls[w].force).norm(), 1e-12 * f_max) << a.walls[w].name;

  const auto shear_a = shear_by_ids(a), shear_b = shear_by_ids(b);
  ASSERT_EQ(shear_a.size(), shear_b.size());
  ASSERT_GT(shear_a.size(), a.particles.size());
  double s_max = 0;
  for (const auto &[key, f] : shear_a)
    s_max = std::max(s_max, f.norm());
  ASSERT_GT(s_max, 0.0);
  for (const auto &[key, f] : shear_a)
    {
      ASSERT_EQ(shear_b.count(key), 1u);
      EXPECT_LT((f - shear_b.at(key)).norm(), 1e-12 * s_max)
          << "contact of ids " << key.first << ", " << key.second;
    }
}

// Two particles whose order the reordering swaps. A small disc/sphere (id 1,
// local index 0) rests under gravity (along -x) on a big fixed one (id 2,
// radius 3 R, index 1) and was given a tangential velocity, so its contact
// carries a shear force F_s (the force on the pair's first particle, index 0).
// A cell of the reordering grid is 2 R + skin = 2.5 R wide and the centres are
// 4 R apart, so the small particle's cell comes after the big one's: the
// rebuild puts the big one first, and the carried history must become -F_s
// (the force on the new first particle). Kept as F_s, the tangential force
// would reverse at the rebuild; the two runs, with and without the rebuild,
// would then part at once.
TYPED_TEST(ContactHistory, ShearForceChangesSignWhenAPairSwapsItsOrder)
{
  constexpr int dim  = TypeParam::value;
  const double  big  = 3 * radius;
  const double  mass = density * Dimension<dim>::volume(radius);
  // Contact stiffness for a static overlap of 0.1 % of the radius.
  const double k    = mass * g / (1e-3 * radius);
  auto         make = [&](const double skin) {
    SimulationSettings<dim> s;
    s.gravity[0]       = -g;
    s.skin             = skin;
    s.reorder_interval = 1;
    s.time_step        = 0.05 * std::sqrt(mass / k);
    Simulation<dim> sim(s);
    sim.materials.push_back(linear_material(2 * k, 2 * k, 0.8, 0.0, density));
    // Small one first, resting at the static overlap m g / k of the contact
    // (k_n of the contact: the two 2k springs in series).
    Vector<dim> x = Vector<dim>::Zero();
    x[0]          = radius + big - mass * g / k;
    sim.particles.add(x, radius, density, 0, 1);
    sim.particles.add(Vector<dim>::Zero(), big, density, 0, 2);
    sim.particles.fixity[1] = fixity::all;
    // Tangential, along y: the shear spring force stays below the slip limit
    // 0.8 m g (checked below), so the contact force is pure history.
    sim.particles.velocity[0][1] = 1e-3;
    sim.initialize();
    return sim;
  };
  Simulation<dim> swapped   = make(0.5 * radius);
  Simulation<dim> reference = make(100 * radius);

  // Run into the stick phase, then rebuild once.
  const std::size_t n_before = 200;
  swapped.run(n_before);
  reference.run(n_before);
  ASSERT_EQ(swapped.n_rebuilds(), 1u);
  ASSERT_EQ(swapped.contacts().size(), 1u);
  ASSERT_EQ(swapped.contacts().touching[0], 1);
  const Vector<dim> shear_before = swapped.contacts().shear_force[0];
  ASSERT_GT(shear_before.norm(), 0.0);
  ASSERT_EQ(swapped.particles.id[0], 1u);

  Vector<dim> carried = Vector<dim>::Zero();
  swapped.add_hook(HookPoint::pre_force, [&](Simulation<dim> &sim) {
    if (sim.n_steps() == n_before)
      carried = sim.contacts().shear_force[0];
  });
  swapped.request_rebuild();
  swapped.step();
  reference.step();
  ASSERT_EQ(swapped.n_rebuilds(), 2u);
  ASSERT_EQ(swapped.particles.id[0], 2u) << "the rebuild should have swapped the two";
  // The history handed over by the rebuild: exactly the negated force.
  EXPECT_EQ(carried, Vector<dim>(-shear_before));

  // And the motion goes on as without the rebuild. Each particle has one
  // contact, so no sum changes its order: measured, the runs agree to the last
  // bit; the bound allows rounding. (Without the change of sign they part by
  // 4e-7 m (2D) and 3e-8 m (3D) in position.)
  const std::size_t n_after = 2000;
  swapped.run(n_after);
  reference.run(n_after);
  EXPECT_EQ(swapped.n_rebuilds(), 2u);
  EXPECT_EQ(reference.energy().slip, 0.0);
  EXPECT_EQ(swapped.contacts().touching[0], 1);
  const auto   i   = index_by_id(swapped.particles).at(1);
  const double v_t = reference.particles.velocity[0][1];
  EXPECT_LT((swapped.particles.position[i] - reference.particles.position[0]).norm(), 1e-12 * radius);
  EXPECT_LE(std::abs(swapped.particles.velocity[i][1] - v_t), 1e-12 * 1e-3);
  EXPECT_LE((swapped.particles.spin[i] - reference.particles.spin[0]).norm(), 1e-12 * (1e-3 / radius));
}

// The rows of the touching contacts' history after a renumbering of the
// particles (ContactList::touching_rows): every touching pair lands in the row
// of its smaller new index, its history negated if its ends swapped, the rows
// in column order, also a row of many contacts (particle 0 touches 40 others;
// rows of more than 16 are sorted another way than short ones); untouched
// pairs are left out. Then adopt() gives each pair of the renumbered list its
// history back.
TEST(ContactHistoryRows, RenumberedRowsHoldEveryTouchingPairOnce)
{
  const std::uint32_t n = 60;
  using Pairs           = std::vector<std::pair<std::uint32_t, std::uint32_t>>;
  // The pair index of a list of pairs (i < j), sorted here.
  const auto index_of = [&](Pairs pairs) {
    std::sort(pairs.begin(), pairs.end());
    PairIndex index;
    index.row_start.assign(n + 1, 0);
    for (const auto &[i, j] : pairs)
      {
        ++index.row_start[i + 1];
        index.row_of.push_back(i);
        index.column.push_back(j);
      }
    for (std::uint32_t i = 0; i < n; ++i)
      index.row_start[i + 1] += index.row_start[i];
    return index;
  };
  Pairs list;
  for (std::uint32_t j = 1; j <= 40; ++j)
    list.push_back({0, j}); // a large particle
  for (std::uint32_t i = 1; i + 3 < n; i += 2)
    list.push_back({i, i + 3});
  ContactList<3> c;
  c.adopt(index_of(list), {}, n);
  std::map<std::pair<std::uint32_t, std::uint32_t>, Vector<3>> old;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (k % 5 != 3) // some pairs do not touch
      {
        c.touching[k]                               = 1;
        c.shear_force[k]                            = Vector<3>(double(k) + 0.25, -double(k), 1.0 / (k + 1));
        old[{c.pairs.row_of[k], c.pairs.column[k]}] = c.shear_force[k];
      }
  std::vector<std::uint32_t> old_to_new(n);
  for (std::uint32_t i = 0; i < n; ++i)
    old_to_new[i] = (37 * i + 11) % n; // a permutation (37 and 60 coprime)
  ASSERT_NE(old_to_new[0], 0u);

  HistoryRows<3> rows;
  c.touching_rows(old_to_new, rows);
  ASSERT_EQ(rows.rows(), n);
  ASSERT_EQ(rows.column.size(), old.size());
  std::size_t n_swapped = 0, longest = 0;
  for (std::uint32_t a = 0; a < n; ++a)
    {
      longest = std::max<std::size_t>(longest, rows.row_start[a + 1] - rows.row_start[a]);
      for (std::uint32_t o = rows.row_start[a]; o < rows.row_start[a + 1]; ++o)
        {
          if (o > rows.row_start[a])
            {
              EXPECT_LT(rows.column[o - 1], rows.column[o]) << "row " << a;
            }
          const std::uint32_t b = rows.column[o];
          EXPECT_LT(a, b);
          // The old pair of these two particles.
          const auto i       = std::find(old_to_new.begin(), old_to_new.end(), a) - old_to_new.begin();
          const auto j       = std::find(old_to_new.begin(), old_to_new.end(), b) - old_to_new.begin();
          const bool swapped = i > j;
          const auto it      = old.find({std::uint32_t(std::min(i, j)), std::uint32_t(std::max(i, j))});
          ASSERT_NE(it, old.end()) << "pair " << a << " " << b;
          EXPECT_EQ(rows.shear_force[o], swapped ? Vector<3>(-it->second) : it->second);
          n_swapped += swapped;
        }
    }
  EXPECT_GT(longest, 16u); // (27: particle 0's partners of a larger new index)
  EXPECT_GT(n_swapped, 5u);

  // The same pairs in the new numbering, rebuilt, get their history back.
  Pairs renumbered;
  for (const auto &[i, j] : list)
    renumbered.push_back({std::min(old_to_new[i], old_to_new[j]), std::max(old_to_new[i], old_to_new[j])});
  c.adopt(index_of(renumbered), rows, n);
  std::size_t n_touching = 0;
  for (std::size_t k = 0; k < c.size(); ++k)
    {
      const std::uint32_t a = c.pairs.row_of[k], b = c.pairs.column[k];
      const auto          i  = std::find(old_to_new.begin(), old_to_new.end(), a) - old_to_new.begin();
      const auto          j  = std::find(old_to_new.begin(), old_to_new.end(), b) - old_to_new.begin();
      const auto          it = old.find({std::uint32_t(std::min(i, j)), std::uint32_t(std::max(i, j))});
      EXPECT_EQ(c.touching[k], it != old.end() ? 1 : 0);
      const Vector<3> expected = it == old.end() ? Vector<3>::Zero()
                                                 : (i > j ? Vector<3>(-it->second) : it->second);
      EXPECT_EQ(c.shear_force[k], expected);
      n_touching += c.touching[k];
    }
  EXPECT_EQ(n_touching, old.size());
}
