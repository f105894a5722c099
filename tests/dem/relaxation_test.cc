// PFC's `ball distribute` and the relaxation of its overlaps.
#include "box_walls.h"
#include "model_helpers.h"

#include <dem/generate/random_packing.h>
#include <dem/generate/relaxation.h>

#include <gtest/gtest.h>

using namespace dem;
using namespace dem::testing;

namespace
{
  /// Distribute at `porosity` in the unit-free box [0, size]^dim, relax, and
  /// check: the solid fraction is the target's within one particle, the
  /// overlaps are relaxed to 1 % of a radius within the step cap, and every
  /// particle stayed in the box.
  template <int dim>
  void distribute_and_relax(const double porosity, const double size)
  {
    RadiusDistribution radii;
    radii.minimum           = 0.4e-3;
    radii.maximum           = 0.6e-3;
    radii.dimension         = dim;
    const Vector<dim> lower = Vector<dim>::Zero(), upper = Vector<dim>::Constant(size);
    const auto        placed = distribute_with_overlap<dim>(porosity, radii, lower, upper, 7);

    double box = 1, solid = 0;
    for (int d = 0; d < dim; ++d)
      box *= size;
    for (const auto &p : placed)
      solid += Dimension<dim>::volume(p.radius);
    EXPECT_NEAR(solid / box, 1 - porosity, Dimension<dim>::volume(radii.maximum) / box);

    Simulation<dim> sim;
    sim.materials = {linear_material(1e6, 1e6, 0.5)};
    sim.walls     = box_walls<dim>(lower, upper, 0);
    for (std::size_t k = 0; k < placed.size(); ++k)
      sim.particles.add(placed[k].centre, placed[k].radius, 2630, 0, k + 1);
    const std::size_t cap   = 20000;
    const std::size_t steps = relax_overlaps(sim, 0.01, cap);
    EXPECT_LT(steps, cap);
    EXPECT_LE(largest_overlap_ratio(sim), 0.01);
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      {
        EXPECT_EQ(sim.particles.velocity[i].norm(), 0.0);
        for (int d = 0; d < dim; ++d)
          {
            EXPECT_GT(sim.particles.position[i][d], 0.0);
            EXPECT_LT(sim.particles.position[i][d], size);
          }
      }
    // The model runs on with its own friction and the ordinary overlap check.
    EXPECT_EQ(sim.materials[0].friction, 0.5);
    EXPECT_NO_THROW(sim.run(100));
  }
} // namespace

// Porosities below what the narrow size range can jam at in a box of 10 to 20
// diameters (its walls loosen the packing), so that the overlaps can vanish.
TEST(Relaxation, DistributedDiscsRelaxToADenseSpecimen) { distribute_and_relax<2>(0.2, 0.02); }

TEST(Relaxation, DistributedSpheresRelaxToADenseSpecimen) { distribute_and_relax<3>(0.45, 0.008); }

// A new layer relaxed on a deposit held in place (the lifts of a dam): the
// held discs' overlaps among themselves cannot relax and do not keep the
// relaxation going; the layer's own do relax, and the held discs stay put.
TEST(Relaxation, ALayerRelaxesOnAHeldDeposit)
{
  Simulation<2> sim;
  sim.materials = {linear_material(1e6, 1e6, 0.5)};
  // Two held discs overlapping by a fifth of a radius...
  sim.particles.add(Vector<2>(0, 0), 1e-3, 2630, 0, 1);
  sim.particles.add(Vector<2>(1.8e-3, 0), 1e-3, 2630, 0, 2);
  // ...and above them two free discs overlapping by a half.
  sim.particles.add(Vector<2>(0, 3e-3), 1e-3, 2630, 0, 3);
  sim.particles.add(Vector<2>(1.5e-3, 3e-3), 1e-3, 2630, 0, 4);
  sim.particles.fixity[0] = sim.particles.fixity[1] = fixity::all;
  const std::size_t cap                             = 20000;
  EXPECT_LT(relax_overlaps(sim, 0.01, cap), cap);
  EXPECT_LE(largest_overlap_ratio(sim, true), 0.01);
  EXPECT_NEAR(largest_overlap_ratio(sim), 0.2, 1e-12);
  EXPECT_EQ(sim.particles.position[0], Vector<2>(0, 0));
  EXPECT_EQ(sim.particles.position[1], Vector<2>(1.8e-3, 0));
}
