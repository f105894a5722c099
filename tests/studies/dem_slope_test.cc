// A slope of discs built by deposit and cut, and its strength reduction.
#include <dem/contact/rolling_linear_law.h>
#include <studies/slope/dem_slope.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <stdexcept>

using namespace studies::slope;

namespace
{
  /// Discs of 2-3 mm on a slope 0.1 m high (about 20 diameters), with
  /// rolling resistance; the sides and base of the same material.
  struct SmallSlope
  {
    SlopeProfile       profile = SlopeProfile::simple(0.1, 26.565, 0.08, 0.05, 0.03);
    dem::Simulation<2> sim;
    DemSlopeSettings   settings;

    SmallSlope()
    {
      dem::SimulationSettings<2> s;
      s.contact_law   = "rrlinear";
      s.local_damping = 0.7;
      sim.set_settings(s);
      dem::Material soil;
      soil.name     = "soil";
      soil.density  = 2650;
      soil.friction = 0.5;
      soil.contact.set("normal stiffness", 2e6);
      soil.contact.set("shear stiffness", 1e6);
      soil.contact.set("rolling friction", 0.2);
      soil.contact.fill_defaults(dem::RollingLinearLaw::entries());
      sim.materials.push_back(soil);
      settings.radii.minimum   = 2e-3;
      settings.radii.maximum   = 3e-3;
      settings.radii.dimension = 2;
    }
  };
} // namespace

TEST(DemSlope, DepositAndCutKeepTheMassAndFollowTheProfile)
{
  SmallSlope       t;
  const BuiltSlope b = build_dem_slope(t.sim, t.profile, 0, 0, t.settings);
  std::cout << b.n_distributed << " discs distributed, " << b.n_cut << " cut, " << b.n_particles
            << " in the slope (porosity " << b.porosity << "); steps: relaxation " << b.relaxation_steps
            << ", deposit " << b.deposit_steps << ", after the cut " << b.cut_steps << "\n";
  EXPECT_EQ(b.n_distributed, b.n_cut + b.n_particles);
  EXPECT_NEAR(b.mass_distributed, b.mass_cut + b.mass, 1e-12 * b.mass_distributed);
  EXPECT_GT(b.n_cut, 0u);
  EXPECT_LE(b.ratio, t.settings.equilibrium_ratio);
  // Every disc inside the profile (a radius of give at the surface after the
  // second settling), and the surface covered: over each stretch of two
  // largest diameters, a disc top within two diameters of it.
  const double d = 2 * t.settings.radii.maximum;
  for (std::size_t i = 0; i < t.sim.particles.size(); ++i)
    {
      const auto &x = t.sim.particles.position[i];
      EXPECT_LE(x[1], t.profile.surface_at(x[0]) + 0.5 * d) << i;
      EXPECT_GE(x[0], t.profile.left());
      EXPECT_LE(x[0], t.profile.right());
    }
  for (double x = t.profile.left() + d; x < t.profile.right() - d; x += d)
    {
      double highest = t.profile.base();
      for (std::size_t i = 0; i < t.sim.particles.size(); ++i)
        if (std::abs(t.sim.particles.position[i][0] - x) <= d)
          highest = std::max(highest, t.sim.particles.position[i][1] + t.sim.particles.radius[i]);
      EXPECT_GE(highest, t.profile.surface_at(x) - 2 * d) << x;
    }
  // A disc's porosity of a 2D packing: 0.1-0.25.
  EXPECT_GT(b.porosity, 0.1);
  EXPECT_LT(b.porosity, 0.25);
}

// Whatever ends a strength reduction, the checkpoint goes and the material
// is back as it was; settings that cannot bracket are refused.
TEST(DemSlope, StrengthReductionCleansUpWhenATrialThrows)
{
  SmallSlope t;
  build_dem_slope(t.sim, t.profile, 0, 0, t.settings);
  const auto file = std::filesystem::temp_directory_path() /
                    ("demfem_dem_slope_" + std::to_string(t.sim.particles.size()) + ".checkpoint");
  DemStrengthReductionSettings s;
  EXPECT_THROW(dem_strength_reduction(t.sim, t.profile, 0, s, file.string()), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(file));
  s.displacement_limit = 6e-3;
  s.surface_layer      = 1e-2;
  s.first_factor       = 3;
  bool checkpoint_seen = false;
  EXPECT_THROW(dem_strength_reduction(t.sim, t.profile, 0, s, file.string(),
                                      [&](const DemStrengthReductionTrial &trial) {
                                        checkpoint_seen = std::filesystem::exists(file);
                                        // The trial ran at the reduced friction.
                                        EXPECT_DOUBLE_EQ(t.sim.materials[0].friction, 0.5 / 3);
                                        EXPECT_EQ(trial.factor, 3);
                                        throw std::runtime_error("stop");
                                      }),
               std::runtime_error);
  EXPECT_TRUE(checkpoint_seen);
  EXPECT_FALSE(std::filesystem::exists(file));
  EXPECT_DOUBLE_EQ(t.sim.materials[0].friction, 0.5);
  EXPECT_DOUBLE_EQ(t.sim.materials[0].contact.get("rolling friction"), 0.2);
}

// The heap test: a column of discs collapses into a heap whose face stands at
// an angle that friction and rolling resistance hold up: less of both, a
// flatter heap; no disc is lost.
TEST(DemSlope, HeapTestAngleOfRepose)
{
  auto heap_of = [](const double friction, const double rolling) {
    SmallSlope t;
    t.sim.materials[0].friction = friction;
    t.sim.materials[0].contact.set("rolling friction", rolling);
    HeapSettings h;
    h.radii         = t.settings.radii;
    h.column_width  = 0.1;
    const Heap heap = angle_of_repose(t.sim, 0, 0, h);
    std::cout << "friction " << friction << ", rolling friction " << rolling << ": angle of repose "
              << heap.angle << " deg (" << heap.n_fitted << " tops, scatter " << heap.scatter << " m, height "
              << heap.height << " m; " << heap.n_particles << " discs, " << heap.steps << " steps)\n";
    EXPECT_NEAR(heap.mass_at_rest, heap.mass, 1e-12 * heap.mass);
    EXPECT_GE(heap.n_fitted, 3u);
    return heap;
  };
  const Heap frictional = heap_of(0.5, 0.2);
  EXPECT_GT(frictional.angle, 15);
  EXPECT_LT(frictional.angle, 45);
  EXPECT_LT(frictional.scatter, 4 * 3e-3);
  const Heap smoother = heap_of(0.15, 0.02);
  EXPECT_LT(smoother.angle, frictional.angle - 5);
}
