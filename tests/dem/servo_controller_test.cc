// Servo-controlled walls hold a stress target.
#include <dem/generate/radius_expansion.h>
#include <dem/generate/random_packing.h>
#include <dem/walls/servo_controller.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

using namespace dem;
using namespace dem::testing;

namespace
{
  template <typename Dim>
  class Servo : public ::testing::Test
  {
  };
  using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
  TYPED_TEST_SUITE(Servo, Dimensions);

  /// A box of walls, as in the generic study's "box": the last wall is the top.
  template <int dim>
  void add_box(Simulation<dim> &sim, const double w, const double h);

  template <>
  void add_box<2>(Simulation<2> &sim, const double w, const double h)
  {
    using S = WallShape<2>::Segment;
    const Vector<2> c(w / 2, h / 2);
    sim.walls.emplace_back("left", S{Vector<2>(0, -h), Vector<2>(0, 2 * h)}, c, 0);
    sim.walls.emplace_back("right", S{Vector<2>(w, -h), Vector<2>(w, 2 * h)}, c, 0);
    sim.walls.emplace_back("bottom", S{Vector<2>(-w, 0), Vector<2>(2 * w, 0)}, c, 0);
    sim.walls.emplace_back("top", S{Vector<2>(-w, h), Vector<2>(2 * w, h)}, c, 0);
  }

  template <>
  void add_box<3>(Simulation<3> &sim, const double w, const double h)
  {
    auto quad = [](Vector<3> a, Vector<3> b, Vector<3> c, Vector<3> d) {
      return walls::make_convex_facet({a, b, c, d});
    };
    const double    l = -w, u = 2 * w;
    const Vector<3> c(w / 2, w / 2, h / 2);
    sim.walls.emplace_back("x0", quad({0, l, -h}, {0, u, -h}, {0, u, 2 * h}, {0, l, 2 * h}), c, 0);
    sim.walls.emplace_back("x1", quad({w, l, -h}, {w, u, -h}, {w, u, 2 * h}, {w, l, 2 * h}), c, 0);
    sim.walls.emplace_back("y0", quad({l, 0, -h}, {u, 0, -h}, {u, 0, 2 * h}, {l, 0, 2 * h}), c, 0);
    sim.walls.emplace_back("y1", quad({l, w, -h}, {u, w, -h}, {u, w, 2 * h}, {l, w, 2 * h}), c, 0);
    sim.walls.emplace_back("bottom", quad({l, l, 0}, {u, l, 0}, {u, u, 0}, {l, u, 0}), c, 0);
    sim.walls.emplace_back("top", quad({l, l, h}, {u, l, h}, {u, u, h}, {l, u, h}), c, 0);
  }
} // namespace

namespace
{
  /// A random packing pressed by a servo-controlled lid whose contacts have
  /// dashpots of `damping_ratio`: after the transient the lid's stress stays
  /// within 1 % of the target, and without gravity the floor carries the same
  /// stress (equilibrium).
  template <int dim>
  void expect_lid_holds_the_target(const double damping_ratio)
  {
    SimulationSettings<dim> s;
    s.gravity       = Vector<dim>::Zero();
    s.local_damping = 0.7;
    Simulation<dim> sim(s);
    sim.materials.push_back(linear_material(2e7, 2e7, 0.3));
    sim.materials.push_back(linear_material(2e7, 2e7, 0.0, damping_ratio)); // frictionless walls
    const double w = dim == 2 ? 0.02 : 0.008, h = dim == 2 ? 0.02 : 0.01;
    add_box<dim>(sim, w, h);
    RadiusDistribution radii;
    radii.minimum     = 0.4e-3;
    radii.maximum     = 0.6e-3;
    Vector<dim> upper = Vector<dim>::Constant(w);
    upper[dim - 1]    = h;
    std::uint64_t id  = 1;
    for (const auto &p :
         place_without_overlap<dim>(dim == 2 ? 200 : 300, radii, Vector<dim>::Zero(), upper, 7))
      sim.particles.add(p.centre, p.radius, 2630, 0, id++);
    const double volume = dim == 2 ? w * h : w * w * h;
    const double area   = dim == 2 ? w : w * w;
    const double target = 1e5;
    Vector<dim>  down   = Vector<dim>::Zero();
    down[dim - 1]       = -1;
    ServoController<dim> servo(
        {sim.walls.size() - 1}, down, [&](const Simulation<dim> &) { return area; }, target, 1.0);
    for (auto &wall : sim.walls)
      wall.material = 1;
    sim.add_hook(HookPoint::end_of_step, [&](Simulation<dim> &m) { servo.update(m); });
    sim.initialize();
    // A dense start (PFC method 1): expand the radii in steps, relaxing between.
    for (const double porosity :
         dim == 2 ? std::vector<double>{0.42} : std::vector<double>{0.6, 0.52, 0.45, 0.40})
      {
        expand_radii_to_porosity(sim.particles, sim.materials, volume, porosity);
        sim.request_rebuild();
        sim.run(3000);
      }
    // Compact until the lid has held the target over a window of 2000 steps.
    double worst = 1;
    for (int window = 0; window < 100 && worst >= 0.01; ++window)
      {
        worst = 0;
        for (int k = 0; k < 2000; ++k)
          {
            sim.step();
            worst = std::max(worst, servo.relative_error());
          }
      }
    EXPECT_LT(worst, 0.01) << "lid at " << sim.walls.back().displacement.transpose() << ", lid contacts "
                           << sim.walls.back().n_contacts << ", t = " << sim.time();
    const double floor_stress = sim.walls[sim.walls.size() - 2].force.dot(down) / area;
    EXPECT_NEAR(floor_stress, target, 0.02 * target);
  }
} // namespace

TYPED_TEST(Servo, HoldsTheStressTarget) { expect_lid_holds_the_target<TypeParam::value>(0); }

// The dashpots of the lid's contacts load it at once when it changes its
// velocity: the servo's gain takes them into account (else, at a damping
// ratio of the contacts with the walls above about 0.05, the loop rings up
// and never holds the target).
TYPED_TEST(Servo, HoldsTheStressTargetWithDampedWallContacts)
{
  expect_lid_holds_the_target<TypeParam::value>(0.3);
}

// Strain-rate control: a platen approaching a fixed one at v = rate L shortens
// the gap as L_n = L_0 (1 - rate dt)^n (the explicit update), which tends to
// L_0 exp(-rate t).
TEST(StrainRate, PlatenGapShrinksExponentially)
{
  SimulationSettings<3> s;
  s.time_step = 1e-4;
  Simulation<3> sim(s);
  sim.materials.push_back(linear_material(1e6, 1e6, 0.5));
  auto top     = floor_wall<3>(1.0, 0);
  top.name     = "top";
  top.velocity = Vector<3>(0, 0, 1.0);
  top.move(0.1); // from z = 0 up to L0 = 0.1
  top.velocity.setZero();
  sim.walls.push_back(top);
  auto gap = [](const Simulation<3> &m) {
    return std::get<walls::ConvexFacet>(m.walls[0].shape).vertices[0][2];
  };
  const double            rate = 2.0;
  StrainRateController<3> control({0}, Vector<3>(0, 0, -1), gap, rate);
  sim.add_hook(HookPoint::end_of_step, [&](Simulation<3> &m) { control.update(m); });
  sim.initialize();
  control.update(sim);
  const int n = 5000;
  sim.run(n);
  EXPECT_NEAR(gap(sim), 0.1 * std::pow(1 - rate * 1e-4, n), 1e-12);
  EXPECT_NEAR(gap(sim), 0.1 * std::exp(-rate * n * 1e-4), 1e-4 * 0.1);
}

// A servo wall pressing on a fixed disc that recedes at speed u must itself
// move at u. The proportional servo then settles u / G below the target
// (G = alpha A / (k dt)); with integral steps the lag vanishes.
TEST(Servo, IntegralTermRemovesTheLagOfAMovingWall)
{
  auto run = [](const double integral_steps) {
    SimulationSettings<2> s;
    s.gravity   = Vector<2>::Zero();
    s.time_step = 1e-6;
    Simulation<2> sim(s);
    sim.materials.push_back(linear_material(1e7, 1e7, 0.0));
    const double r = 1e-3, u = 0.05;
    sim.particles.add(Vector<2>(0, 0), r, 2630, 0, 1);
    sim.particles.fixity[0]   = fixity::all;
    sim.particles.velocity[0] = Vector<2>(0, -u);
    auto top                  = floor_wall<2>(0.01, 0); // y = 0, normal +y
    top.name                  = "top";
    sim.walls.push_back(top);
    sim.walls[0].velocity = Vector<2>(0, r - 0.02 * r); // place it with a small overlap
    sim.walls[0].move(1.0);
    sim.walls[0].velocity.setZero();
    const double       area = 1e-3, target = 1e5;
    ServoController<2> servo(
        {0}, Vector<2>(0, -1), [=](const Simulation<2> &) { return area; }, target, 1.0, 0.5);
    servo.set_integral_steps(integral_steps);
    sim.add_hook(HookPoint::end_of_step, [&](Simulation<2> &m) { servo.update(m); });
    sim.initialize();
    sim.run(20000);
    const double k = sim.walls[0].normal_stiffness;
    return std::make_pair(target - servo.measured_stress(), u * k * s.time_step / (0.5 * area));
  };
  const auto [lag, predicted] = run(0);
  EXPECT_GT(predicted, 4e-3 * 1e5); // a lag worth removing
  EXPECT_NEAR(lag, predicted, 0.02 * predicted);
  const auto [pi_lag, unused] = run(100);
  (void)unused;
  EXPECT_LT(std::abs(pi_lag), 1e-6 * 1e5);
  EXPECT_THROW(ServoController<2>(
                   {0}, Vector<2>(0, 1), [](const Simulation<2> &) { return 1.0; }, 1, 1)
                   .set_integral_steps(-1),
               std::invalid_argument);
}

// A confining cylinder under a radial servo: four fixed spheres a distance e
// from the axis at right angles, radius r, against the inside of the
// cylinder. The servo shrinks the radius until the four contacts carry the
// target stress over the (given) lateral area: 4 k (e + r - R) = sigma A, so
// R = e + r - sigma A / (4 k), with k the contact's normal stiffness. The net
// force on the wall is zero; its radial load is the sum of the four.
TEST(RadialServo, CylinderRadiusSettlesWhereTheContactsCarryTheTarget)
{
  SimulationSettings<3> s;
  s.gravity   = Vector<3>::Zero();
  s.time_step = 1e-6;
  Simulation<3> sim(s);
  sim.materials.push_back(linear_material(2e5, 2e5, 0.0)); // contacts of 1e5 N/m
  const double r = 1e-3, e = 4e-3, k = 1e5;
  for (int q = 0; q < 4; ++q)
    {
      const double angle = 0.5 * dem::pi * q;
      sim.particles.add(Vector<3>(e * std::cos(angle), e * std::sin(angle), 1e-3), r, 2630, 0, q + 1);
      sim.particles.fixity[q] = fixity::all;
    }
  const double radius0 = e + r + 0.2e-3; // not touching yet
  sim.walls.emplace_back("cylinder",
                         walls::Cylinder{Vector<3>(0, 0, 0), Vector<3>(0, 0, 1), radius0, 2e-3, true},
                         Vector<3>::Zero(), 0);
  const double area = 2 * dem::pi * e * 2e-3, target = 1e5;
  auto         servo = ServoController<3>::radial(
              {0}, [=](const Simulation<3> &) { return area; }, target, 0.5, 0.5);
  servo.set_integral_steps(100);
  EXPECT_TRUE(servo.is_radial());
  sim.add_hook(HookPoint::end_of_step, [&](Simulation<3> &m) { servo.update(m); });
  sim.initialize();
  sim.run(20000);
  const auto  &c        = std::get<walls::Cylinder>(sim.walls[0].shape);
  const double expected = e + r - target * area / (4 * k);
  EXPECT_NEAR(c.radius, expected, 1e-6 * r);
  EXPECT_NEAR(servo.measured_stress(), target, 1e-6 * target);
  EXPECT_NEAR(sim.walls[0].radial_load, 4 * k * (e + r - c.radius), 1e-9 * sim.walls[0].radial_load);
  EXPECT_EQ(sim.walls[0].n_contacts, 4u);
  EXPECT_LT(sim.walls[0].force.norm(), 1e-9 * sim.walls[0].radial_load);

  // Without the servo the radius changes at the set rate, and the surface's
  // material points move radially at that speed.
  Wall<3> wall         = sim.walls[0];
  wall.radial_velocity = -0.01;
  const double before  = std::get<walls::Cylinder>(wall.shape).radius;
  for (int step = 0; step < 1000; ++step)
    wall.move(1e-6);
  EXPECT_NEAR(std::get<walls::Cylinder>(wall.shape).radius, before - 1e-5, 1e-15);
  const Vector<3> v = wall.velocity_at(Vector<3>(0, 3e-3, 0.5e-3));
  EXPECT_NEAR(v[1], -0.01, 1e-15);
  EXPECT_NEAR(v[0], 0.0, 1e-15);
  EXPECT_GE(wall.max_travel(1e-6, 0.0), 0.01 * 1e-6);
}
