// A plane P pulse through a strip FE - DEM - FE (COUPLING.md, T-C3, a short
// version): a square lattice of discs (a chain along the strip: its 1D
// modulus is the contact stiffness, its density m / a^2) in a far field of
// the same modulus and density, the band two elements wide. The pulse is
// checked against the same strip all FE: little energy comes back from the
// bands, the transmitted pulse keeps its peak and its arrival, momentum of the
// coupled model and the energy ledger close.
#include <coupling/coupled_model.h>
#include <fem/meshes.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

namespace
{
  using namespace dealii;

  constexpr double radius = 0.01, spacing = 2 * radius, stiffness = 1e6, disc_density = 2650;
  constexpr double length = 6, height = 0.2, cell = 0.1;
  constexpr double dem_begin = 2, dem_end = 4;
  constexpr double pulse_centre = 1.2, pulse_width = 0.2, pulse_strain = 1e-3;

  double disc_mass() { return disc_density * M_PI * radius * radius; }
  double density() { return disc_mass() / (spacing * spacing); }
  double wave_speed() { return std::sqrt(stiffness / density()); }

  /// The far field: the strip, lateral motion fixed, with dashpot ends or
  /// fixed ones, the pulse going right as its initial state (set after setup).
  void strip(fem::FarField<2> &field, const bool absorbing)
  {
    fem::box<2>(field.triangulation(), Point<2>(length, height),
                {static_cast<unsigned int>(length / cell + 0.5),
                 static_cast<unsigned int>(height / cell + 0.5)});
    // lambda = mu, lambda + 2 mu = k: the chain's 1D modulus.
    const double mu = stiffness / 3;
    field.set_zone(0, fem::Zone{"chain", 2 * mu * 1.25, 0.25, density()});
    field.fix(2, {1});
    field.fix(3, {1});
    if (absorbing)
      for (unsigned int b : {0u, 1u})
        field.add_absorbing_boundary({b, density(), wave_speed(), std::sqrt(mu / density()), {}});
    else
      {
        field.fix(0, {0});
        field.fix(1, {0});
      }
  }

  /// u = e sigma sqrt(pi/2) (1 - erf((x - c t - x0) / (sigma sqrt 2))): strain -e g,
  /// velocity c e g (a compression going right).
  void start_pulse(fem::FarField<2> &field, const double dt)
  {
    const double c = wave_speed();
    field.set_dynamic_state(
        [](const Point<2> &x) {
          Tensor<1, 2> u;
          u[0] = pulse_strain * pulse_width * std::sqrt(M_PI / 2) *
                 (1 - std::erf((x[0] - pulse_centre) / (pulse_width * std::sqrt(2.0))));
          return u;
        },
        [c, dt](const Point<2> &x) {
          const double s = (x[0] - pulse_centre + c * dt / 2) / pulse_width;
          Tensor<1, 2> v;
          v[0] = c * pulse_strain * std::exp(-s * s / 2);
          return v;
        });
  }

  void add_chain(dem::Simulation<2> &sim)
  {
    dem::SimulationSettings<2> s;
    sim.set_settings(s);
    // Contact stiffness k: the two sides' stiffnesses in series.
    sim.materials.push_back(
        dem::testing::linear_material(2 * stiffness, 2 * stiffness, 0.0, 0.0, disc_density));
    std::uint64_t id = 1;
    for (double y = radius; y < height; y += spacing)
      for (double x = dem_begin + radius; x < dem_end; x += spacing)
        {
          const std::size_t i     = sim.particles.add(dem::Vector<2>(x, y), radius, disc_density, 0, id++);
          sim.particles.fixity[i] = dem::fixity::translation(1) | dem::fixity::rotation(0);
        }
  }

  struct Probes
  {
    std::vector<double> time, reflected, transmitted;
  };

  /// Velocity at x = 0.4 (what comes back) and x = 5 (what went through).
  void record(const fem::FarField<2> &field, const fem::FarField<2>::PointMonitor &m, const double t,
              Probes &p)
  {
    const auto v = field.velocities(m);
    p.time.push_back(t);
    p.reflected.push_back(v[0][0]);
    p.transmitted.push_back(v[1][0]);
  }

  /// Energy that passed a probe in a time window, rho c H int v^2 dt.
  double passed_energy(const std::vector<double> &t, const std::vector<double> &v, const double from,
                       const double to)
  {
    double e = 0;
    for (std::size_t k = 1; k < t.size(); ++k)
      if (t[k] > from && t[k] <= to)
        e += v[k] * v[k] * (t[k] - t[k - 1]);
    return density() * wave_speed() * height * e;
  }

  std::pair<double, double> peak(const Probes &p)
  {
    std::size_t best = 0;
    for (std::size_t k = 0; k < p.transmitted.size(); ++k)
      if (p.transmitted[k] > p.transmitted[best])
        best = k;
    return {p.transmitted[best], p.time[best]};
  }
} // namespace

TEST(WaveBar, PulseCrossesTheDemZoneWithLittleReflection)
{
  const double c   = wave_speed();
  const double end = 8.4 / c; // before the right end's echo comes back to x = 0.4

  // The coupled strip.
  fem::FarField<2>   field(MPI_COMM_WORLD, 1);
  dem::Simulation<2> dem;
  strip(field, true);
  add_chain(dem);
  const auto region = coupling::DemRegion<2>::box(Point<2>(dem_begin, 0), Point<2>(dem_end, height),
                                                  {true, true, false, false});
  coupling::CoupledModel<2> model(dem, field, coupling::OverlapBand<2>(region, 2 * cell));
  const auto               &band = model.setup();
  EXPECT_EQ(band.fewest_particles_per_cell, 25u);
  const double dt = model.time_step();
  start_pulse(field, dt);
  model.tie();
  const double initial = field.kinetic_energy() + field.strain_energy();
  const auto   probes  = field.monitor({Point<2>(0.4, 0.1), Point<2>(5.0, 0.1)});
  Probes       coupled;
  // The ledger from the first step until the pulse reaches the dashpot at
  // the right end (which the ledger does not count).
  double first_balance = 0, largest_drift = 0;
  while (model.time() < end)
    {
      model.step();
      record(field, probes, model.time(), coupled);
      const double balance = model.ledger().balance();
      if (first_balance == 0)
        first_balance = balance;
      if (model.time() < (length - pulse_centre - 4.5 * pulse_width) / c)
        largest_drift = std::max(largest_drift, std::abs(balance - first_balance));
    }

  // The same strip all FE, with the same time step.
  fem::FarField<2> whole(MPI_COMM_WORLD, 1);
  strip(whole, true);
  whole.setup();
  whole.start_dynamics();
  start_pulse(whole, dt);
  const auto probes_whole = whole.monitor({Point<2>(0.4, 0.1), Point<2>(5.0, 0.1)});
  Probes     reference;
  while (whole.time() < end - 0.5 * dt)
    {
      whole.advance(dt);
      record(whole, probes_whole, whole.time(), reference);
    }

  // Reflections: from the first band back at x = 0.4 by (2 x 0.8 + 0.8) / c,
  // from the second by (2 x 2.8 + 0.8) / c.
  const double first    = passed_energy(coupled.time, coupled.reflected, 0, 4.4 / c) / initial;
  const double second   = passed_energy(coupled.time, coupled.reflected, 4.4 / c, end) / initial;
  const double baseline = passed_energy(reference.time, reference.reflected, 0, end) / initial;
  RecordProperty("reflected_first_band", std::to_string(first));
  RecordProperty("reflected_second_band", std::to_string(second));
  std::printf("reflected energy: first band %.3e, second band %.3e (all FE %.3e)\n", first, second, baseline);
  EXPECT_LT(first, 0.01);
  EXPECT_LT(second, 0.01);

  // The transmitted pulse against the closed form (peak c e, arrival of its
  // centre at x = 5): as close as the all-FE strip's, whose own dispersion
  // (four elements per pulse width) is the larger part of the error.
  const auto [peak_coupled, arrival_coupled] = peak(coupled);
  const auto [peak_whole, arrival_whole]     = peak(reference);
  const double peak_exact = c * pulse_strain, arrival_exact = (5.0 - pulse_centre) / c;
  std::printf(
      "transmitted peak %.5f m/s at %.5f s (all FE %.5f m/s at %.5f s; closed form %.5f m/s at %.5f s)\n",
      peak_coupled, arrival_coupled, peak_whole, arrival_whole, peak_exact, arrival_exact);
  EXPECT_LT(std::abs(peak_coupled - peak_exact), std::abs(peak_whole - peak_exact) + 0.005 * peak_exact);
  EXPECT_LT(std::abs(arrival_coupled - arrival_exact),
            std::abs(arrival_whole - arrival_exact) + 0.005 * arrival_exact);
  EXPECT_LT(std::abs(peak_coupled - peak_exact), 0.04 * peak_exact);
  EXPECT_LT(std::abs(arrival_coupled - arrival_exact), 0.02 * arrival_exact);

  // Energy: the ledger closes while the pulse crosses, and the constraints
  // lose next to nothing of it.
  const double lost = model.ledger().coupling_dissipation / initial;
  std::printf("ledger drift %.2e, coupling dissipation %.2e of the initial energy\n", largest_drift / initial,
              lost);
  EXPECT_LT(largest_drift, 1e-4 * initial);
  EXPECT_LT(std::abs(lost), 1e-3);
}
