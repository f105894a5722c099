// The cyclic-loading study: the damping a loop gives against the closed form
// of the contact law's dashpots (one contact, a regular packing), the
// Hardin-Drnevich fits, and the study's curves of a small specimen.
#include <dem/simulation.h>
#include <studies/compression/compression_results.h>
#include <studies/cyclic/cyclic_results.h>
#include <studies/study_runner.h>
#include <tests/dem/model_helpers.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>
#include <vector>

using namespace study_test;

namespace
{
  constexpr double pi = 3.14159265358979323846;

  /// The loop of a top wall moved harmonically, u = A sin(omega t) downward,
  /// onto columns of `n_rows` discs (radius R) on a floor, every contact
  /// preloaded by `preload` overlap, between side walls; discs fixed in place when `fixed`. The
  /// study's analysis of the last of `n_cycles` cycles (force on the top wall
  /// against u, one row per step).
  studies::compression::CycleResult wall_loop(const int n_columns, const int n_rows, const bool fixed,
                                              const double kn, const double beta, const double omega,
                                              const double amplitude, const double preload,
                                              const int n_cycles, const int steps_per_cycle)
  {
    const double               r = 1e-3;
    dem::SimulationSettings<2> s;
    s.gravity       = dem::Vector<2>::Zero();
    s.local_damping = 0;
    s.time_step     = 2 * pi / omega / steps_per_cycle;
    dem::Simulation<2> sim(s);
    sim.materials.push_back(dem::testing::linear_material(kn, kn, 0.0, beta, 2600));
    const double width = 4 * r * n_columns;
    sim.walls.push_back(dem::testing::floor_wall<2>(width, 0));
    auto top = dem::testing::floor_wall<2>(width, 0);
    // The ceiling: the floor turned over, at the top of the preloaded columns.
    const double height = 2 * r * n_rows - preload * (n_rows + 1);
    top.shape  = dem::WallShape<2>::Segment{dem::Vector<2>(width, height), dem::Vector<2>(-width, height)};
    top.centre = dem::Vector<2>(0, height);
    top.name   = "ceiling";
    sim.walls.push_back(top);
    // Side walls press the columns together as much (a lone chain of discs
    // buckles); frictionless, they and the rows' contacts carry no vertical load.
    const double side = 2 * r * n_columns - preload * (n_columns + 1);
    for (const double x : {0.0, side})
      sim.walls.emplace_back(x == 0 ? "left" : "right",
                             dem::WallShape<2>::Segment{dem::Vector<2>(x, -height),
                                                        dem::Vector<2>(x, 2 * height)},
                             dem::Vector<2>(x, 0), 0);
    std::uint64_t id = 1;
    for (int c = 0; c < n_columns; ++c)
      for (int k = 0; k < n_rows; ++k)
        {
          sim.particles.add(dem::Vector<2>(r - preload + c * (2 * r - preload),
                                           r - preload + k * (2 * r - preload)),
                            r, 2600, 0, id++);
          if (fixed)
            sim.particles.fixity.back() = dem::fixity::all;
        }
    sim.initialize();
    std::vector<int>    cycle;
    std::vector<double> q, e, ev;
    const int           n  = n_cycles * steps_per_cycle;
    const double        dt = sim.time_step();
    for (int step = 0; step < n; ++step)
      {
        const double u_next   = amplitude * std::sin(omega * (step + 1) * dt);
        const double u_now    = -sim.walls[1].displacement[1];
        sim.walls[1].velocity = dem::Vector<2>(0, -(u_next - u_now) / dt);
        sim.step();
        cycle.push_back(step / steps_per_cycle + 1);
        q.push_back(sim.walls[1].force[1]); // the discs push the ceiling up
        e.push_back(-sim.walls[1].displacement[1]);
        ev.push_back(0);
      }
    const auto cycles = studies::compression::analyse_cycles(cycle, q, e, ev, false);
    EXPECT_EQ(cycles.size(), static_cast<std::size_t>(n_cycles));
    return cycles.back();
  }
} // namespace

// One contact, a fixed disc under a wall moved harmonically: a spring k and a
// dashpot c = 2 beta sqrt(m k) (the wall's contact takes the disc's mass),
// whose loop has the damping ratio c omega / (2 k) and the secant modulus k.
// The loop the study reads gives both within 1 %.
TEST(CyclicDamping, ASingleContactGivesTheDashpotsClosedForm)
{
  const double kn = 2e6, k = 0.5 * kn; // the disc's and the wall's springs in series
  const double m = 2600 * pi * 1e-6, beta = 0.5;
  const double omega = 0.05 * std::sqrt(k / m), c = 2 * beta * std::sqrt(m * k);
  const auto   loop = wall_loop(1, 1, true, kn, beta, omega, 1e-6, 1e-5, 4, 1000);
  EXPECT_NEAR(loop.damping_ratio, c * omega / (2 * k), 0.01 * c * omega / (2 * k));
  EXPECT_NEAR(loop.secant_modulus, k, 0.01 * k);
  // Without the dashpot the loop closes.
  const auto elastic = wall_loop(1, 1, true, kn, 0.0, omega, 1e-6, 1e-5, 4, 1000);
  EXPECT_LT(elastic.damping_ratio, 1e-3 * c * omega / (2 * k));
}

// A regular packing: three columns of four discs between a floor and a
// ceiling moved harmonically, free to move (side walls hold the square
// lattice; frictionless, no shear). Each column is a chain of
// Kelvin contacts (wall contacts with the disc's mass, disc contacts with
// half of it) and disc masses; its dynamic stiffness K* = F / U from the
// chain's equations, -m omega^2 X_j = z_{j+1} (X_{j+1} - X_j) - z_j (X_j -
// X_{j-1}), z = k + i omega c, closed form of a steady harmonic loop:
// D = Im K* / (2 Re K*), secant Re K*. The study's loop gives both within 1 %.
TEST(CyclicDamping, ARegularPackingGivesTheChainsClosedForm)
{
  const int    rows = 4, columns = 3;
  const double kn = 2e6, k = 0.5 * kn;
  const double m = 2600 * pi * 1e-6, beta = 0.5;
  const double omega = 0.05 * std::sqrt(k / m);
  const auto   loop  = wall_loop(columns, rows, false, kn, beta, omega, 1e-6, 1e-5, 8, 1000);

  // The chain: contact j (1..rows+1) below disc j; the ceiling's is rows+1.
  using cplx = std::complex<double>;
  std::vector<cplx> z(rows + 2);
  for (int j = 1; j <= rows + 1; ++j)
    {
      const double mc = j == 1 || j == rows + 1 ? m : 0.5 * m;
      z[j]            = cplx(k, omega * 2 * beta * std::sqrt(mc * k));
    }
  // (z_j + z_{j+1} - m omega^2) X_j - z_j X_{j-1} - z_{j+1} X_{j+1} = 0, X_0 = 0,
  // X_{rows+1} = U = 1: a tridiagonal solve (Thomas).
  std::vector<cplx> diag(rows + 1), lower(rows + 1), upper(rows + 1), rhs(rows + 1, 0.0), x(rows + 2, 0.0);
  for (int j = 1; j <= rows; ++j)
    {
      diag[j]  = z[j] + z[j + 1] - m * omega * omega;
      lower[j] = -z[j];
      upper[j] = -z[j + 1];
    }
  rhs[rows] = z[rows + 1]; // U = 1
  for (int j = 2; j <= rows; ++j)
    {
      const cplx w = lower[j] / diag[j - 1];
      diag[j] -= w * upper[j - 1];
      rhs[j] -= w * rhs[j - 1];
    }
  x[rows] = rhs[rows] / diag[rows];
  for (int j = rows - 1; j >= 1; --j)
    x[j] = (rhs[j] - upper[j] * x[j + 1]) / diag[j];
  const cplx   stiffness = static_cast<double>(columns) * z[rows + 1] * (1.0 - x[rows]);
  const double damping   = stiffness.imag() / (2 * stiffness.real());
  EXPECT_NEAR(loop.damping_ratio, damping, 0.01 * damping);
  EXPECT_NEAR(loop.secant_modulus, stiffness.real(), 0.01 * stiffness.real());
  // The chain is softer than one contact and damps less than a wall contact alone.
  EXPECT_LT(stiffness.real(), columns * k / rows);
}

// The small-strain modulus is the slope of the first quarter cycle: the
// rows of cycle 1 up to its largest strain, whatever follows.
TEST(CyclicResults, FirstLoadingModulusIsTheSlopeOfTheFirstQuarter)
{
  std::vector<int>    cycle;
  std::vector<double> e, q;
  for (int k = 0; k < 5; ++k) // before the cycles: left out
    {
      cycle.push_back(0);
      e.push_back(0);
      q.push_back(7e3 * k);
    }
  for (int k = 0; k <= 100; ++k)
    {
      const double phase = 2 * pi * k / 100;
      cycle.push_back(k < 100 ? 1 : 2);
      e.push_back(1e-4 * std::sin(phase));
      // The loading branch is linear (E = 50 MPa), the unloading softer.
      q.push_back(3e3 + (k <= 25 ? 5e7 * e.back() : 4e7 * e.back() + 1e3));
    }
  EXPECT_NEAR(studies::cyclic::first_loading_modulus(cycle, e, q), 5e7, 1e-6 * 5e7);
  EXPECT_TRUE(std::isnan(studies::cyclic::first_loading_modulus({0, 0, 0}, {0, 1, 2}, {0, 1, 2})));
}

// The fit finds the reference strain and the damping bounds of points made
// from the Hardin-Drnevich curves, and keeps D_min at zero where the points
// would make it negative.
TEST(CyclicResults, HardinDrnevichFitRecoversItsCurves)
{
  const double        ref = 2e-3, dmin = 0.01, dmax = 0.25;
  std::vector<double> eps, ratio, damping;
  for (const double x : {1e-5, 1e-4, 1e-3, 3e-3, 1e-2})
    {
      eps.push_back(x);
      ratio.push_back(1 / (1 + x / ref));
      damping.push_back(dmin + (dmax - dmin) * (1 - ratio.back()));
    }
  const auto fit = studies::cyclic::fit_hardin_drnevich(eps, ratio, damping);
  EXPECT_NEAR(fit.reference_strain, ref, 1e-6 * ref);
  EXPECT_NEAR(fit.damping_minimum, dmin, 1e-9);
  EXPECT_NEAR(fit.damping_maximum, dmax, 1e-9);
  EXPECT_LT(fit.modulus_rms, 1e-9);
  EXPECT_NEAR(fit.modulus_ratio(ref), 0.5, 1e-12);

  for (auto &d : damping)
    d -= 0.05; // D_min would be -0.04
  const auto held = studies::cyclic::fit_hardin_drnevich(eps, ratio, damping);
  EXPECT_EQ(held.damping_minimum, 0.0);
  EXPECT_GT(held.damping_maximum, 0.0);
  EXPECT_TRUE(std::isnan(studies::cyclic::fit_hardin_drnevich({}, {}, {}).reference_strain));
}

namespace
{
  const fs::path small_cyclic_deck = DEMFEM_SOURCE_DIR "/tests/studies/decks/cyclic_2d_small.prm";
} // namespace

// The study on the small biaxial specimen at 1e-5 .. 1e-2: the loops span
// the amplitudes asked, the secant modulus falls and the damping ratio rises
// with the amplitude, at 1e-5 the secant modulus is the first loading's
// small-strain modulus within 5 %, and the Hardin-Drnevich curve follows the
// points. Two processes (one thread each) give the same table, bit for bit,
// as one process of two threads.
TEST(CyclicStudy, ModulusFallsAndDampingRisesWithTheAmplitude)
{
  const fs::path dir     = run_deck_in(small_cyclic_deck, "cyclic_small", {});
  const auto     summary = read(dir / "summary.json");
  const auto     asked   = values(summary, "strain amplitude");
  const auto     got     = values(summary, "measured strain amplitude");
  const auto     secant  = values(summary, "secant modulus of the last cycle [Pa]");
  const auto     damping = values(summary, "damping ratio of the last cycle");
  ASSERT_EQ(secant.size(), 4u) << summary;
  ASSERT_EQ(got.size(), 4u) << summary;
  for (std::size_t k = 0; k < secant.size(); ++k)
    {
      EXPECT_NEAR(got[k], asked[k], 0.01 * asked[k]);
      if (k > 0)
        {
          EXPECT_LT(secant[k], secant[k - 1]);
          EXPECT_GT(damping[k], damping[k - 1]);
        }
    }
  EXPECT_NEAR(single_value(summary, "secant modulus at the smallest amplitude / E_max"), 1.0, 0.05);
  EXPECT_TRUE(has(summary, "\"modulus falls with the amplitude\": true")) << summary;
  EXPECT_TRUE(has(summary, "\"damping rises with the amplitude\": true")) << summary;
  const double ref = single_value(summary, "Hardin-Drnevich reference strain");
  EXPECT_GT(ref, 1e-4); // E/E_max is near 1 there
  EXPECT_LT(ref, 1e-2); // and below 1/2 at 1e-2
  EXPECT_LT(single_value(summary, "Hardin-Drnevich modulus ratio rms misfit"), 0.1);
  EXPECT_LT(damping[0], 0.01); // no slip, no dashpots: the loop hardly opens
  EXPECT_GT(damping[3], 0.1);

  const fs::path two = fresh_dir("cyclic_small_two_processes");
  write_deck_with(small_cyclic_deck, two / "deck.prm",
                  {{"output directory", two.string()}, {"processes", "2"}});
  EXPECT_EQ(run_demfem("run --quiet " + (two / "deck.prm").string()).second, 0);
  EXPECT_TRUE(has(read(two / "summary.json"), "\"processes\": 2"));
  const auto table = read(dir / "modulus_reduction.csv");
  EXPECT_FALSE(table.empty());
  EXPECT_EQ(read(two / "modulus_reduction.csv"), table);
}

// Deck errors name the key: more than one confining pressure (the amplitudes
// are the tests), amplitudes or stress ratios out of order, stress-controlled
// loading for the modulus reduction; in the compression study, constant
// volume with monotonic loading or with a membrane.
TEST(CyclicStudy, BadDecksNameTheKey)
{
  const std::vector<std::pair<std::map<std::string, std::string>, std::string>> cases = {
      {{{"confining pressures", "100e3, 200e3"}}, "confining pressures"},
      {{{"strain amplitudes", "1e-3, 1e-4"}}, "strain amplitudes"},
      {{{"waveform", "sine\n  set loading = cyclic stress"}}, "loading"},
      {{{"cyclic stress ratios", "0.3, 0.2"}, {"test", "cyclic resistance"}}, "cyclic stress ratios"}};
  for (const auto &[entries, key] : cases)
    {
      const fs::path dir    = fresh_dir("cyclic_bad");
      auto           e      = entries;
      e["output directory"] = dir.string();
      write_deck_with(small_cyclic_deck, dir / "deck.prm", e);
      try
        {
          studies::run_deck((dir / "deck.prm").string());
          ADD_FAILURE() << "no error for " << key;
        }
      catch (const std::exception &error)
        {
          EXPECT_TRUE(has(error.what(), "'" + key + "'")) << error.what();
          EXPECT_TRUE(has(error.what(), "deck.prm")) << error.what();
        }
    }
  const fs::path biaxial = DEMFEM_SOURCE_DIR "/tests/studies/decks/biaxial_2d_small.prm";
  for (const bool membrane : {false, true})
    {
      const fs::path dir = fresh_dir("cyclic_bad_volume");
      write_deck_with(biaxial, dir / "deck.prm",
                      {{"output directory", dir.string()},
                       {"confinement", membrane ? "membrane" : "walls"},
                       {"loading", membrane ? "cyclic stress" : "monotonic"},
                       {"waveform", "sine\n  set cyclic confinement = constant volume"}});
      const std::string extra = membrane ? "membrane" : "";
      try
        {
          studies::run_deck((dir / "deck.prm").string());
          ADD_FAILURE() << "no error for constant volume" << extra;
        }
      catch (const std::exception &error)
        {
          EXPECT_TRUE(has(error.what(), "'cyclic confinement'")) << error.what();
          EXPECT_TRUE(has(error.what(), extra.empty() ? "monotonic" : "membrane")) << error.what();
        }
    }
}

// Constant volume (undrained): two-way stress cycles at CSR 0.2 and 0.3 from
// 100 kPa on the small specimen, looser (consolidated at friction 0.25) and
// denser (0.1). The volume is held to 1e-6 (in fact to round-off), the
// looser specimen's least mean effective stress falls cycle by cycle to
// liquefaction, sooner at the larger ratio, and the denser one outlasts it at
// CSR 0.2.
TEST(CyclicStudy, ConstantVolumeLooseLiquefiesInFewerCyclesThanDense)
{
  const std::map<std::string, std::string> common = {{"test", "cyclic resistance"}, {"cycles", "30"}};
  auto                                     with   = [&](std::map<std::string, std::string> extra) {
    extra.insert(common.begin(), common.end());
    return extra;
  };
  const fs::path loose = run_deck_in(small_cyclic_deck, "cyclic_loose",
                                     with({{"consolidation friction", "0.25"},
                                           {"cyclic stress ratios", "0.2, 0.3"}}));
  const auto     l     = read(loose / "summary.json");
  const auto     n     = values(l, "cycles to liquefaction");
  ASSERT_EQ(n.size(), 2u) << l;
  EXPECT_LT(n[1], n[0]);
  EXPECT_TRUE(has(l, "\"fewer cycles at a larger stress ratio\": true")) << l;
  for (const double ev : values(l, "largest volumetric strain"))
    EXPECT_LT(ev, 1e-6);
  const auto cycles = all_rows(loose / "csr_0.2" / "confining_100kPa" / "cycles.csv");
  ASSERT_GE(cycles.size(), 3u);
  for (std::size_t k = 1; k < cycles.size(); ++k)
    EXPECT_LT(cycles[k].at("least mean stress [Pa]"), cycles[k - 1].at("least mean stress [Pa]"));
  EXPECT_LT(cycles.back().at("least mean stress [Pa]"), 0.5 * 100e3);

  const fs::path dense = run_deck_in(small_cyclic_deck, "cyclic_dense",
                                     with({{"consolidation friction", "0.1"},
                                           {"cyclic stress ratios", "0.2"}}));
  const auto     d     = read(dense / "summary.json");
  for (const double ev : values(d, "largest volumetric strain"))
    EXPECT_LT(ev, 1e-6);
  // Not liquefied within the 30 cycles, or later than the looser specimen.
  const auto nd = values(d, "cycles to liquefaction");
  EXPECT_TRUE(nd.empty() || nd[0] > n[0]) << d;
  EXPECT_GT(single_value(d, "mean stress at the end / p0"),
            values(l, "mean stress at the end / p0").at(0) + 0.3);
}
