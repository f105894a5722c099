// Explicit dynamics: plane waves leave through a dashpot boundary, and an
// elastic soil column on a compliant base amplifies vertically incident
// shear waves as the closed-form transfer function says.
#include <fem/closed_forms.h>
#include <fem/far_field.h>
#include <fem/meshes.h>

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

namespace
{
  using namespace dealii;

  /// Energy left in a column after a plane pulse travelling down has met the
  /// dashpot base, over the energy of the pulse. `component` 1: P wave
  /// (vertical motion), 0: S wave (horizontal motion).
  double reflected_energy(unsigned int component, unsigned int degree)
  {
    const double     height = 100, width = 1;
    fem::FarField<2> column(MPI_COMM_WORLD, degree);
    fem::box<2>(column.triangulation(), Point<2>(width, height), {1, degree == 1 ? 200u : 100u});
    const fem::Zone soil{"soil", 1.0e8, 0.25, 2000};
    column.set_zone(0, soil);
    // Only the wave's own component moves (a laterally infinite medium).
    const unsigned int other = 1 - component;
    column.fix(0, {other});
    column.fix(1, {other});
    column.add_absorbing_boundary({2, soil.density, soil.p_wave_speed(), soil.s_wave_speed(), {}});
    column.setup();
    column.start_dynamics();
    const double c  = component == 1 ? soil.p_wave_speed() : soil.s_wave_speed();
    const double dt = column.stable_time_step();
    // u(y, t) = A f(y - y0 + c t): a Gaussian pulse centred at y0 going down.
    const double amplitude = 1e-3, y0 = 50, spread = 5;
    auto         f  = [&](double s) { return amplitude * std::exp(-s * s / (2 * spread * spread)); };
    auto         df = [&](double s) { return -s / (spread * spread) * f(s); };
    column.set_dynamic_state(
        [&](const Point<2> &x) {
          Tensor<1, 2> u;
          u[component] = f(x[1] - y0);
          return u;
        },
        [&](const Point<2> &x) {
          // The velocity at t = -dt/2 (the scheme's half step).
          Tensor<1, 2> v;
          v[component] = c * df(x[1] - y0 - c * dt / 2);
          return v;
        });
    const double initial = column.kinetic_energy() + column.strain_energy();
    // The pulse (6 spreads wide) is out of the column after (y0 + 6 spread) / c.
    const double end = (y0 + 6 * spread) / c;
    while (column.time() < end)
      column.advance(dt);
    return (column.kinetic_energy() + column.strain_energy()) / initial;
  }

  struct Amplification
  {
    double peak_frequency, peak;
  };

  /// First peak of |surface velocity / incident velocity| of an elastic
  /// layer on a compliant base, found on a fine frequency grid.
  Amplification column_amplification(double height, const fem::Zone &soil, double rock_speed,
                                     double rock_density)
  {
    fem::FarField<2>   column(MPI_COMM_WORLD, 2);
    const unsigned int cells = static_cast<unsigned int>(height / 1.0);
    fem::box<2>(column.triangulation(), Point<2>(1.0, height), {1, cells});
    column.set_zone(0, soil);
    column.fix(0, {1});
    column.fix(1, {1});
    column.fix(2, {1});
    const double pulse = 0.05, delay = 0.3;
    auto         incident = [&](double t) {
      const double s = (t - delay) / pulse;
      return std::exp(-s * s);
    };
    column.add_absorbing_boundary(
        {2, rock_density, rock_speed * std::sqrt(2 * (1 - 0.25) / (1 - 2 * 0.25)), rock_speed, [&](double t) {
           return Tensor<1, 2>({incident(t), 0.0});
         }});
    column.setup();
    column.start_dynamics();
    const double dt = column.stable_time_step();
    // Long enough for the column's ringing to die out by radiation.
    const double        duration = 30;
    std::vector<double> surface, times;
    const Point<2>      top(0.5, height);
    while (column.time() < duration)
      {
        column.advance(dt);
        surface.push_back(column.velocity_at(top)[0]);
        times.push_back(column.time() - dt / 2);
      }
    auto transfer = [&](double frequency) {
      std::complex<double> out = 0, in = 0;
      for (std::size_t k = 0; k < surface.size(); ++k)
        {
          const std::complex<double> phase = std::exp(
              std::complex<double>(0, -2 * M_PI * frequency * times[k]));
          out += surface[k] * phase;
          in += incident(times[k]) * phase;
        }
      return std::abs(out / in);
    };
    const double  f1 = soil.s_wave_speed() / (4 * height);
    Amplification best{0, 0};
    for (double frequency = 0.5 * f1; frequency < 1.5 * f1; frequency += 0.001 * f1)
      {
        const double a = transfer(frequency);
        if (a > best.peak)
          best = {frequency, a};
      }
    return best;
  }
} // namespace

TEST(AbsorbingBoundary, PWaveReflectsUnderTwoPercent)
{
  for (unsigned int degree : {1u, 2u})
    {
      const double r = reflected_energy(1, degree);
      std::printf("P wave, Q%u: reflected energy ratio %.2e\n", degree, r);
      EXPECT_LT(r, 0.02);
    }
}

TEST(AbsorbingBoundary, SWaveReflectsUnderTwoPercent)
{
  for (unsigned int degree : {1u, 2u})
    {
      const double r = reflected_energy(0, degree);
      std::printf("S wave, Q%u: reflected energy ratio %.2e\n", degree, r);
      EXPECT_LT(r, 0.02);
    }
}

TEST(SoilColumn, AmplificationMatchesTransferFunction)
{
  // 30 m of soft soil (Vs 200 m/s) on rock (Vs 1000 m/s): impedance ratio 0.15.
  const double        height = 30, rock_speed = 1000, rock_density = 2400;
  const fem::Zone     soil{"soil", 2 * 1800 * 200.0 * 200.0 * 1.25, 0.25, 1800};
  const Amplification measured = column_amplification(height, soil, rock_speed, rock_density);
  // The closed form's first peak on the same grid.
  const double  f1 = soil.s_wave_speed() / (4 * height);
  Amplification exact{0, 0};
  for (double frequency = 0.5 * f1; frequency < 1.5 * f1; frequency += 0.001 * f1)
    {
      const double a = std::abs(fem::closed_form::layer_on_half_space(frequency, height, soil.s_wave_speed(),
                                                                      soil.density, 0, rock_speed,
                                                                      rock_density));
      if (a > exact.peak)
        exact = {frequency, a};
    }
  std::printf("first resonance %.4f Hz (closed form %.4f), peak %.3f (closed form %.3f)\n",
              measured.peak_frequency, exact.peak_frequency, measured.peak, exact.peak);
  EXPECT_NEAR(measured.peak_frequency, exact.peak_frequency, 0.02 * exact.peak_frequency);
  EXPECT_NEAR(measured.peak, exact.peak, 0.05 * exact.peak);
}

namespace
{
  /// Horizontal surface velocity histories of a soil layer under a vertically
  /// incident shear pulse: in the middle of a wide 2D model with free-field
  /// sides, and in a one-cell column (the laterally infinite layer).
  struct Histories
  {
    std::vector<double> wide_middle, wide_edge, column;
  };

  Histories layer_with_free_field(bool free_field)
  {
    const double    height = 20, width = 60, rock_density = 2400, rock_speed = 800;
    const fem::Zone soil{"soil", 2 * 1800 * 200.0 * 200.0 * 1.25, 0.25, 1800};
    auto            incident = [](double t) {
      const double s = (t - 0.2) / 0.04;
      return Tensor<1, 2>({std::exp(-s * s), 0.0});
    };
    const fem::AbsorbingBoundary<2> base{2, rock_density, rock_speed * std::sqrt(3.0), rock_speed, incident};
    auto                            column = std::make_shared<fem::FarField<2>>(MPI_COMM_SELF, 2);
    fem::box<2>(column->triangulation(), Point<2>(2, height), {1, 10});
    column->set_zone(0, soil);
    column->fix(0, {1});
    column->fix(1, {1});
    column->add_absorbing_boundary(base);
    column->setup();
    column->start_dynamics();

    fem::FarField<2> wide(MPI_COMM_WORLD, 2);
    fem::box<2>(wide.triangulation(), Point<2>(width, height), {30, 10});
    wide.set_zone(0, soil);
    wide.add_absorbing_boundary(base);
    if (free_field)
      {
        wide.add_free_field(0, soil.density, soil.p_wave_speed(), soil.s_wave_speed(), column);
        wide.add_free_field(1, soil.density, soil.p_wave_speed(), soil.s_wave_speed(), column);
      }
    else
      {
        wide.add_absorbing_boundary({0, soil.density, soil.p_wave_speed(), soil.s_wave_speed(), {}});
        wide.add_absorbing_boundary({1, soil.density, soil.p_wave_speed(), soil.s_wave_speed(), {}});
      }
    wide.setup();
    wide.start_dynamics();
    const double dt = std::min(wide.stable_time_step(), column->stable_time_step());
    Histories    h;
    while (wide.time() < 2.0)
      {
        if (!free_field)
          column->advance(dt);
        wide.advance(dt);
        h.wide_middle.push_back(wide.velocity_at(Point<2>(width / 2, height))[0]);
        h.wide_edge.push_back(wide.velocity_at(Point<2>(2, height))[0]);
        h.column.push_back(column->velocity_at(Point<2>(1, height))[0]);
      }
    return h;
  }

  double largest_difference(const std::vector<double> &a, const std::vector<double> &b)
  {
    double d = 0, scale = 0;
    for (std::size_t k = 0; k < a.size(); ++k)
      {
        d     = std::max(d, std::abs(a[k] - b[k]));
        scale = std::max(scale, std::abs(b[k]));
      }
    return d / scale;
  }
} // namespace

TEST(FreeField, WideLayerMovesAsTheColumn)
{
  // With free-field sides the whole wide layer moves as the laterally
  // infinite one, up to its edges; with plain dashpots the edges do not.
  const Histories with          = layer_with_free_field(true);
  const double    middle        = largest_difference(with.wide_middle, with.column);
  const double    edge          = largest_difference(with.wide_edge, with.column);
  const Histories without       = layer_with_free_field(false);
  const double    edge_dashpots = largest_difference(without.wide_edge, without.column);
  std::printf("free field: middle %.2e, edge %.2e of the peak; dashpots only: edge %.2e\n", middle, edge,
              edge_dashpots);
  // Measured: 1.2 % and 1.0 % of the peak with free-field sides, 67 % at the
  // edge with dashpots alone.
  EXPECT_LT(middle, 0.02);
  EXPECT_LT(edge, 0.02);
  EXPECT_GT(edge_dashpots, 10 * edge);
}

TEST(ClosedForm, LayeredTransferFunctionReducesToOneLayer)
{
  // One layer, and two equal layers of half the thickness, give the
  // single-layer transfer function; a layer of the rock's own properties
  // changes nothing but the phase.
  using namespace fem::closed_form;
  for (const double f : {0.3, 1.1, 1.7, 4.2})
    {
      const std::complex<double> one = layer_on_half_space(f, 30, 200, 1800, 0.05, 1000, 2400);
      const std::complex<double> a   = layers_on_half_space(f, {{30, 200, 1800, 0.05}}, 1000, 2400);
      const std::complex<double> b   = layers_on_half_space(f, {{12, 200, 1800, 0.05}, {18, 200, 1800, 0.05}},
                                                            1000, 2400);
      const std::complex<double> c   = layers_on_half_space(f, {{30, 200, 1800, 0.05}, {25, 1000, 2400, 0}},
                                                            1000, 2400);
      EXPECT_NEAR(std::abs(a - one), 0, 1e-12 * std::abs(one));
      EXPECT_NEAR(std::abs(b - one), 0, 1e-12 * std::abs(one));
      EXPECT_NEAR(std::abs(c), std::abs(one), 1e-12 * std::abs(one));
    }
}
