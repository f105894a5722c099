// Contacts with 3D facets and cylinders, moving walls, and the load on walls.
#include <dem/simulation.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

using namespace dem;
using namespace dem::testing;

namespace
{
  /// A horizontal cylinder (axis x) of radius R, contact from inside.
  Wall<3> drum(const double radius, const double length, const std::uint16_t material)
  {
    walls::Cylinder c;
    c.base_centre         = Vector<3>(-0.5 * length, 0, 0);
    c.axis                = Vector<3>::UnitX();
    c.radius              = radius;
    c.height              = length;
    c.contact_from_inside = true;
    return Wall<3>("drum", c, Vector<3>::Zero(), material);
  }
} // namespace

// A sphere at rest at the bottom of a horizontal cylinder: the cylinder carries
// its weight (statics), with the overlap m g / k of the linear law.
TEST(WallContact, SphereRestsInsideCylinder)
{
  SimulationSettings<3> s;
  s.gravity       = Vector<3>(0, 0, -9.81);
  s.local_damping = 0.7;
  Simulation<3> sim(s);
  const double  k = 1e6, r = 2e-3, big_r = 0.05;
  sim.materials.push_back(linear_material(2 * k, 2 * k, 0.5)); // in series: k
  sim.walls.push_back(drum(big_r, 0.1, 0));
  sim.particles.add(Vector<3>(0, 0, -big_r + 1.01 * r), r, 2630, 0, 1);
  sim.initialize();
  sim.run(20000);
  const double m = sim.particles.mass[0];
  EXPECT_NEAR(sim.walls[0].force[2], -m * 9.81, 1e-6 * m * 9.81);
  EXPECT_NEAR(sim.walls[0].force[1], 0.0, 1e-9 * m * 9.81);
  const double overlap = r - (sim.particles.position[0][2] + big_r);
  EXPECT_NEAR(overlap, m * 9.81 / k, 1e-4 * m * 9.81 / k);
}

// A spinning drum drags a sphere up its wall until friction and gravity
// balance: the sphere sits at the angle where tan(angle) = mu (rolling is
// stopped by fixing the sphere's spin, so it slides on the wall).
TEST(WallContact, SpinningCylinderDragsSphereToTheFrictionAngle)
{
  SimulationSettings<3> s;
  s.gravity       = Vector<3>(0, 0, -9.81);
  s.local_damping = 0.7; // the sphere swings about its rest angle like a pendulum
  Simulation<3> sim(s);
  const double  mu = 0.4, r = 2e-3, big_r = 0.05;
  sim.materials.push_back(linear_material(2e6, 2e6, mu));
  sim.walls.push_back(drum(big_r, 0.1, 0));
  sim.walls[0].spin = Vector<3>(2.0, 0, 0); // rad/s about the axis
  sim.particles.add(Vector<3>(0, 0, -big_r + r), r, 2630, 0, 1);
  sim.particles.fixity[0] = fixity::rotation(0) | fixity::rotation(1) | fixity::rotation(2);
  sim.initialize();
  while (sim.time() < 3.0)
    sim.step();
  // Position angle from the bottom; the sphere slips at the wall, so the
  // tangential force is mu N: tan(angle) = mu.
  const Vector<3> x     = sim.particles.position[0];
  const double    angle = std::atan2(std::abs(x[1]), -x[2]);
  EXPECT_NEAR(std::tan(angle), mu, 0.01 * mu);
}

// A facet moving into a particle held in place: the force is k u for the
// overlap u the wall has travelled into it, and the wall carries the opposite.
TEST(WallContact, MovingFacetPushesHeldParticle)
{
  SimulationSettings<3> s;
  s.time_step = 1e-6;
  Simulation<3> sim(s);
  const double  k = 1e6, r = 1e-3;
  sim.materials.push_back(linear_material(2 * k, 2 * k, 0.5));
  sim.walls.push_back(floor_wall<3>(0.01, 0));
  sim.walls[0].velocity = Vector<3>(0, 0, 0.01);
  sim.particles.add(Vector<3>(0, 0, r), r, 2630, 0, 1);
  sim.particles.fixity[0] = fixity::all;
  sim.initialize();
  sim.run(10);
  const double u = sim.walls[0].displacement[2];
  EXPECT_NEAR(u, 10 * 1e-6 * 0.01, 1e-15);
  EXPECT_NEAR(sim.particles.force[0][2], k * u, 1e-9 * k * u);
  EXPECT_NEAR(sim.walls[0].force[2], -k * u, 1e-9 * k * u);
}

// A segment wall spinning about its centre moves its end points on a circle.
TEST(WallContact, SpinningSegmentRotatesAboutItsCentre)
{
  Wall<2> w("bar", WallShape<2>::Segment{Vector<2>(-1, 0), Vector<2>(1, 0)}, Vector<2>::Zero(), 0);
  w.spin[0] = pi / 2; // a quarter turn per second
  for (int s = 0; s < 1000; ++s)
    w.move(1e-3);
  const auto &seg = std::get<WallShape<2>::Segment>(w.shape);
  EXPECT_NEAR(seg.b[0], 0.0, 1e-12);
  EXPECT_NEAR(seg.b[1], 1.0, 1e-12);
  EXPECT_NEAR(w.velocity_at(Vector<2>(0, 1))[0], -pi / 2, 1e-12);
}
