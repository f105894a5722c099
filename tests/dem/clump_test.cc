// Rigid clumps: mass properties of unions of pebbles against closed forms,
// rigid-body motion (free flight, a drop on a floor), balls replaced by
// clumps, thread-count independence and restarts.
#include <dem/clumps/clump_template.h>
#include <dem/core/deterministic_reduction.h>
#include <dem/io/snapshot_writer.h>
#include <dem/simulation.h>
#include <tests/dem/box_walls.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

using namespace dem;
using namespace dem::testing;
namespace fs = std::filesystem;

namespace
{
  // ---------------------------------------------------------------------
  // Closed forms.

  /// Moments of the part of a disc of radius r beyond a chord at distance a
  /// from its centre (a circular segment), per unit thickness: area, first
  /// moment along the axis towards the chord, polar moment about the disc's
  /// centre. With x = r cos(t), t in [0, alpha], cos(alpha) = a / r:
  ///   A  = r^2 (alpha - sin(alpha) cos(alpha)),  M = 2/3 r^3 sin^3(alpha),
  ///   J  = int (x^2 + y^2) dA
  ///      = r^4/4 (alpha - sin(4 alpha)/4) + 2/3 r^4 (3 alpha/8 - sin(2 alpha)/4 + sin(4 alpha)/32).
  struct Moments
  {
    double area, first, polar;
  };
  Moments circular_segment(const double r, const double a)
  {
    const double al = std::acos(a / r), s = std::sin(al);
    return {r * r * (al - s * std::cos(al)), 2.0 / 3.0 * r * r * r * s * s * s,
            std::pow(r, 4) / 4.0 * (al - std::sin(4 * al) / 4.0) +
                2.0 / 3.0 * std::pow(r, 4) *
                    (3.0 * al / 8.0 - std::sin(2 * al) / 4.0 + std::sin(4 * al) / 32.0)};
  }

  /// Union of discs (r1 at the origin, r2 at (d, 0)), |r1 - r2| < d < r1 + r2:
  /// area, centroid x and polar moment about the centroid (unit density).
  struct Union2
  {
    double area, centroid, polar;
  };
  Union2 two_discs(const double r1, const double r2, const double d)
  {
    // The common chord is at x = a1 from the first centre.
    const double  a1 = (d * d + r1 * r1 - r2 * r2) / (2 * d), a2 = d - a1;
    const Moments s1 = circular_segment(r1, a1), s2 = circular_segment(r2, a2);
    const double  area = pi * r1 * r1 + pi * r2 * r2 - s1.area - s2.area;
    // First moments about the origin: the second segment lies towards -x from
    // its centre.
    const double first = d * pi * r2 * r2 - s1.first - (d * s2.area - s2.first);
    // Polar moments about the origin (parallel axes).
    const double polar = pi * std::pow(r1, 4) / 2 + pi * std::pow(r2, 4) / 2 + d * d * pi * r2 * r2 -
                         s1.polar - (s2.polar - 2 * d * s2.first + d * d * s2.area);
    const double x = first / area;
    return {area, x, polar - area * x * x};
  }

  /// Moments of a sphere's part beyond the plane z = a (a spherical cap), by
  /// the antiderivatives of its slices of radius^2 r^2 - z^2: volume, first
  /// moment along z, int z^2 dV and the axial moment int (x^2 + y^2) dV.
  struct CapMoments
  {
    double volume, first, zz, axial;
  };
  CapMoments sphere_part(const double r, const double a)
  {
    const double r2 = r * r;
    auto         v  = [&](double z) { return pi * (r2 * z - z * z * z / 3); };
    auto         m  = [&](double z) { return pi * (r2 * z * z / 2 - std::pow(z, 4) / 4); };
    auto         zz = [&](double z) { return pi * (r2 * z * z * z / 3 - std::pow(z, 5) / 5); };
    // (pi/2) int (r^2 - z^2)^2 dz
    auto ax = [&](double z) { return pi / 2 * (r2 * r2 * z - 2 * r2 * z * z * z / 3 + std::pow(z, 5) / 5); };
    return {v(r) - v(a), m(r) - m(a), zz(r) - zz(a), ax(r) - ax(a)};
  }

  /// Union of spheres of radii r[k] at z[k] on the z axis, where only
  /// neighbours overlap (and no three): volume, centroid z, axial moment and
  /// transverse moment about the centroid.
  struct UnionOnAxis
  {
    double volume, centroid, axial, transverse;
  };
  UnionOnAxis spheres_on_axis(const std::vector<double> &r, const std::vector<double> &z)
  {
    double v = 0, first = 0, zz = 0, axial = 0;
    for (std::size_t k = 0; k < r.size(); ++k)
      {
        const CapMoments s = sphere_part(r[k], -r[k]);
        v += s.volume;
        first += z[k] * s.volume;
        zz += s.zz + z[k] * z[k] * s.volume;
        axial += s.axial;
      }
    for (std::size_t k = 0; k + 1 < r.size(); ++k)
      {
        // The lens of k and k+1: the cap of k beyond the plane at a1 from its
        // centre and the cap of k+1 on the near side of it.
        const double     d  = z[k + 1] - z[k];
        const double     a1 = (d * d + r[k] * r[k] - r[k + 1] * r[k + 1]) / (2 * d), a2 = d - a1;
        const CapMoments c1 = sphere_part(r[k], a1), c2 = sphere_part(r[k + 1], a2);
        v -= c1.volume + c2.volume;
        first -= z[k] * c1.volume + c1.first + z[k + 1] * c2.volume - c2.first;
        zz -= c1.zz + 2 * z[k] * c1.first + z[k] * z[k] * c1.volume;
        zz -= c2.zz - 2 * z[k + 1] * c2.first + z[k + 1] * z[k + 1] * c2.volume;
        axial -= c1.axial + c2.axial;
      }
    const double c = first / v;
    return {v, c, axial, axial / 2 + zz - v * c * c};
  }

  template <typename Dim>
  class Clump : public ::testing::Test
  {
  };
  using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
  TYPED_TEST_SUITE(Clump, Dimensions);

  /// An asymmetric template: three overlapping pebbles of different radii,
  /// not on a line.
  template <int dim>
  ClumpTemplate<dim> asymmetric_template(const double scale = 1e-3)
  {
    std::vector<Pebble<dim>> p(3);
    p[0] = {Vector<dim>::Zero(), 1.0 * scale};
    p[1] = {Vector<dim>::Unit(0) * 1.2 * scale, 0.8 * scale};
    p[2] = {Vector<dim>(Vector<dim>::Unit(1) * 0.9 * scale + Vector<dim>::Unit(0) * 0.3 * scale),
            0.6 * scale};
    if constexpr (dim == 3)
      p[2].centre[2] = 0.4 * scale;
    return ClumpTemplate<dim>(p);
  }

  /// The largest relative change of the distances between pebbles of each
  /// clump against the template's.
  template <int dim>
  double rigidity_error(const Simulation<dim> &sim)
  {
    double worst = 0;
    for (std::size_t c = 0; c < sim.clumps.size(); ++c)
      for (auto a = sim.clumps.pebble_start[c]; a < sim.clumps.pebble_start[c + 1]; ++a)
        for (auto b = a + 1; b < sim.clumps.pebble_start[c + 1]; ++b)
          {
            const double d0 = (sim.clumps.pebble_offset[a] - sim.clumps.pebble_offset[b]).norm();
            const double d  = (sim.particles.position[sim.clumps.pebble_index[a]] -
                              sim.particles.position[sim.clumps.pebble_index[b]])
                                 .norm();
            worst = std::max(worst, std::abs(d - d0) / d0);
          }
    return worst;
  }
} // namespace

// ---------------------------------------------------------------------------
// Mass properties.

// Two overlapping discs, equal and unequal: area, centroid and polar moment of
// the union (the lens counted once) within 1e-6 of the closed form at the
// default resolution.
TEST(ClumpMassProperties, TwoOverlappingDiscs)
{
  for (const auto &[r1, r2, d] :
       {std::tuple{1.0, 1.0, 1.2}, std::tuple{1.0, 0.6, 1.1}, std::tuple{0.5, 0.9, 0.5}})
    {
      const Union2 exact = two_discs(r1, r2, d);
      const auto   m     = union_mass_properties<2>({{Vector<2>(0, 0), r1}, {Vector<2>(d, 0), r2}});
      EXPECT_NEAR(m.volume / exact.area, 1.0, 1e-6) << r1 << " " << r2 << " " << d;
      EXPECT_NEAR(m.centroid[0], exact.centroid, 1e-6 * d);
      EXPECT_NEAR(m.centroid[1], 0.0, 1e-12);
      EXPECT_NEAR(m.inertia(0, 0) / exact.polar, 1.0, 1e-6);
    }
  // Apart, the union is the two discs: pi r^2 each, polar moments by parallel axes.
  const auto m = union_mass_properties<2>({{Vector<2>(0, 0), 1.0}, {Vector<2>(3, 0), 1.0}});
  EXPECT_NEAR(m.volume / (2 * pi), 1.0, 1e-6);
  EXPECT_NEAR(m.inertia(0, 0) / (2 * (pi / 2 + pi * 1.5 * 1.5)), 1.0, 1e-6);
}

// Two and three overlapping spheres (on an axis turned off the coordinate
// axes): volume, centroid, and the principal moments (axial, and twice the
// transverse) within 1e-4 of the closed form at the default resolution; the
// template's body frame has the axial moment on the axis of the pebbles.
TEST(ClumpMassProperties, OverlappingSpheres)
{
  const Vector<3> axis = Vector<3>(1.0, 2.0, 0.5).normalized();
  const Vector<3> base(0.3, -0.2, 0.1);
  for (const auto &[r, z] :
       {std::pair<std::vector<double>, std::vector<double>>{{1.0, 1.0}, {0.0, 1.3}},
        std::pair<std::vector<double>, std::vector<double>>{{1.0, 0.7}, {0.0, 1.2}},
        std::pair<std::vector<double>, std::vector<double>>{{1.0, 0.8, 0.9}, {0.0, 1.2, 2.3}}})
    {
      const UnionOnAxis      exact = spheres_on_axis(r, z);
      std::vector<Pebble<3>> pebbles;
      for (std::size_t k = 0; k < r.size(); ++k)
        pebbles.push_back({Vector<3>(base + z[k] * axis), r[k]});
      const auto m = union_mass_properties<3>(pebbles);
      EXPECT_NEAR(m.volume / exact.volume, 1.0, 1e-4);
      EXPECT_LT((m.centroid - (base + exact.centroid * axis)).norm(), 1e-4);
      // The tensor about the centroid: axial on the axis, transverse across it.
      const double    axial      = axis.dot(m.inertia * axis);
      const Vector<3> across     = axis.cross(Vector<3>::UnitZ()).normalized();
      const double    transverse = across.dot(m.inertia * across);
      EXPECT_NEAR(axial / exact.axial, 1.0, 1e-4);
      EXPECT_NEAR(transverse / exact.transverse, 1.0, 1e-4);
      EXPECT_LT((m.inertia * axis - axial * axis).norm(), 1e-4 * axial); // a principal axis

      const ClumpTemplate<3> t(pebbles);
      EXPECT_EQ(t.volume(), m.volume);
      // Ascending: the axial moment of an elongated body is the smallest.
      EXPECT_NEAR(t.principal_inertia()[0] / exact.axial, 1.0, 1e-4);
      EXPECT_NEAR(t.principal_inertia()[1] / exact.transverse, 1.0, 1e-4);
      EXPECT_NEAR(t.principal_inertia()[2] / exact.transverse, 1.0, 1e-4);
      const Vector<3> body_x = t.reference_orientation() * Vector<3>::UnitX();
      EXPECT_NEAR(std::abs(body_x.dot(axis)), 1.0, 1e-6);
      // The body-frame pebbles are the reference ones moved to the centroid
      // and turned: distances kept, centroid at the origin.
      for (std::size_t k = 0; k < pebbles.size(); ++k)
        {
          const Vector<3> back = t.reference_orientation() * t.pebbles()[k].centre + m.centroid;
          EXPECT_LT((back - pebbles[k].centre).norm(), 1e-12);
        }
    }
}

// The error falls with the resolution, as resolution^-3/2 on the whole (not
// monotonically: the rows fall differently on the pebbles' edges).
TEST(ClumpMassProperties, ConvergesWithResolution)
{
  const UnionOnAxis exact = spheres_on_axis({1.0, 0.7}, {0.0, 1.2});
  for (const auto &[n, bound] : {std::pair{50u, 1e-3}, std::pair{200u, 1e-4}, std::pair{1000u, 1e-5}})
    {
      const auto m = union_mass_properties<3>({{Vector<3>::Zero(), 1.0}, {Vector<3>(0, 0, 1.2), 0.7}}, n);
      EXPECT_LT(std::abs(m.volume / exact.volume - 1), bound) << n;
    }
  EXPECT_THROW(union_mass_properties<3>({}), std::invalid_argument);
  EXPECT_THROW(union_mass_properties<3>({{Vector<3>::Zero(), -1.0}}), std::invalid_argument);
}

// Scaling: the volume-equivalent diameter is what was asked for, volume and
// inertia scale as s^dim and s^(dim+2) exactly; given mass properties are
// taken as they are.
TYPED_TEST(Clump, TemplateScalingAndGivenProperties)
{
  constexpr int            dim = TypeParam::value;
  const ClumpTemplate<dim> t   = asymmetric_template<dim>();
  const auto               s   = t.with_equivalent_diameter(4e-3);
  EXPECT_NEAR(s.equivalent_diameter(), 4e-3, 1e-15);
  const double f = 4e-3 / t.equivalent_diameter();
  EXPECT_NEAR(s.volume() / (t.volume() * std::pow(f, dim)), 1.0, 1e-14);
  EXPECT_NEAR(s.principal_inertia()[0] / (t.principal_inertia()[0] * std::pow(f, dim + 2)), 1.0, 1e-14);
  EXPECT_NEAR(s.bounding_radius() / t.bounding_radius(), f, 1e-14);
  EXPECT_NEAR(s.volume(), Dimension<dim>::volume(2e-3), 1e-14 * s.volume());

  // A single pebble with its exact disc or sphere properties.
  MassProperties<dim> given;
  given.volume = Dimension<dim>::volume(1.0);
  given.inertia.setIdentity();
  given.inertia *= Dimension<dim>::inertia(given.volume, 1.0);
  const ClumpTemplate<dim> one({{Vector<dim>::Zero(), 1.0}}, given);
  EXPECT_EQ(one.volume(), given.volume);
  EXPECT_EQ(one.principal_inertia()[0], given.inertia(0, 0));
  MassProperties<dim> bad = given;
  bad.volume              = -1;
  EXPECT_THROW(ClumpTemplate<dim>({{Vector<dim>::Zero(), 1.0}}, bad), std::invalid_argument);
}

// ---------------------------------------------------------------------------
// Motion.

// A clump in free flight (no gravity, no contact): the linear and angular
// momentum stay exactly, the centroid moves at constant velocity, the
// rotational kinetic energy stays (3D, within 1e-8 relative, general spin
// and spin about a principal axis, which it keeps), the pebbles keep their
// relative distances to rounding.
TYPED_TEST(Clump, FreeFlightConservesMomentumAndEnergy)
{
  constexpr int dim = TypeParam::value;
  for (int about_axis = 0; about_axis < 2; ++about_axis)
    {
      Simulation<dim>         sim;
      SimulationSettings<dim> s;
      s.time_step = 1e-5;
      sim.set_settings(s);
      sim.materials          = {linear_material(1e5, 1e5, 0.5)};
      const auto        q    = RigidRotation<dim>::uniform(0.3, 0.6, 0.2);
      const std::size_t c    = sim.add_clump(asymmetric_template<dim>(), Vector<dim>::Zero(), q, 0);
      Vector<dim>       v    = Vector<dim>::Zero();
      v[0]                   = 0.3;
      v[1]                   = -0.1;
      sim.clumps.velocity[c] = v;
      Rotation<dim> w        = Rotation<dim>::Constant(20.0);
      if constexpr (dim == 3)
        {
          if (about_axis)
            w = 30.0 * (sim.clumps.rotation_matrix(c) * Vector<3>::UnitZ()); // largest moment
          else
            w = Rotation<dim>(20.0, -35.0, 12.0);
        }
      sim.clumps.set_spin(c, w);
      sim.initialize();
      const Rotation<dim> l0           = sim.clumps.angular_momentum[c];
      const double        e0           = sim.energy().kinetic;
      const std::size_t   n            = 20000; // 3 to 9 turns
      double              worst_energy = 0, worst_axis = 0;
      for (std::size_t k = 0; k < n; ++k)
        {
          sim.step();
          worst_energy = std::max(worst_energy, std::abs(sim.energy().kinetic / e0 - 1));
          if constexpr (dim == 3)
            if (about_axis)
              worst_axis = std::max(worst_axis, sim.clumps.spin[c].cross(l0).norm() / (w.norm() * l0.norm()));
        }
      EXPECT_EQ(sim.clumps.angular_momentum[c], l0);
      EXPECT_EQ(sim.clumps.velocity[c], v);
      EXPECT_LT((sim.clumps.position[c] - v * sim.time()).norm(), 1e-12);
      EXPECT_LT(worst_energy, 1e-8) << "about a principal axis: " << about_axis;
      EXPECT_LT(worst_axis, 1e-8);
      EXPECT_LT(rigidity_error(sim), 1e-12);
      EXPECT_EQ(sim.contacts().size(), 0u); // its pebbles never pair up
      // The pebbles move with the body: velocity v + w x r.
      const auto r = sim.clumps.rotation_matrix(c);
      for (auto k = sim.clumps.pebble_start[c]; k < sim.clumps.pebble_start[c + 1]; ++k)
        {
          const auto i = sim.clumps.pebble_index[k];
          EXPECT_LT((sim.particles.velocity[i] -
                     (v + Dimension<dim>::cross(sim.clumps.spin[c],
                                                Vector<dim>(r * sim.clumps.pebble_offset[k]))))
                        .norm(),
                    1e-12);
          EXPECT_EQ(sim.particles.spin[i], sim.clumps.spin[c]);
        }
      if (dim == 2)
        break;
    }
}

namespace
{
  /// A clump of the asymmetric template dropped, turning, on a floor from a
  /// few radii up: linear springs, no dashpot.
  template <int dim>
  void drop_model(Simulation<dim> &sim, const double friction, const double local_damping,
                  const double safety = 0.8)
  {
    SimulationSettings<dim> s;
    s.gravity[up<dim>] = -9.81;
    s.local_damping    = local_damping;
    s.time_step_safety = safety;
    sim.set_settings(s);
    sim.materials             = {linear_material(2e4, 1e4, friction)};
    sim.walls                 = {floor_wall<dim>(1.0, 0)};
    Vector<dim> x             = Vector<dim>::Zero();
    x[up<dim>]                = 4e-3;
    const std::size_t c       = sim.add_clump(asymmetric_template<dim>(), x,
                                              RigidRotation<dim>::uniform(0.7, 0.1, 0.4), 0);
    sim.clumps.velocity[c][0] = 0.01;
    sim.clumps.set_spin(c, Rotation<dim>::Constant(15.0));
    sim.initialize();
  }

  /// Run `sim` (one clump, one wall) n steps; returns the impulse of gravity
  /// and the wall on the clump summed over the steps and the largest
  /// rigidity error, and counts the steps with a wall contact.
  template <int dim>
  Vector<dim> run_counting_impulse(Simulation<dim> &sim, const double duration, std::size_t &touching_steps,
                                   double &worst_rigidity)
  {
    const double m       = sim.clumps.mass[0];
    Vector<dim>  impulse = Vector<dim>::Zero();
    touching_steps       = 0;
    worst_rigidity       = 0;
    const auto h1        = sim.add_hook(HookPoint::post_force, [&](Simulation<dim> &s) {
      impulse += (m * s.settings().gravity - s.walls[0].force) * s.time_step();
      touching_steps += s.walls[0].n_contacts > 0;
    });
    const auto h2        = sim.add_hook(HookPoint::end_of_step, [&](Simulation<dim> &s) {
      worst_rigidity = std::max(worst_rigidity, rigidity_error(s));
    });
    while (sim.time() < duration)
      sim.step();
    sim.remove_hook(h1);
    sim.remove_hook(h2);
    return impulse;
  }
} // namespace

// A clump dropped on a frictionless floor bounces, its weight off its
// pebbles' line of action turning it: its momentum changes by the impulse of
// gravity and the floor (summed step by step), its pebbles keep their
// distances, and the energy account balances (kinetic + strain = initial +
// gravity work, the clump's rotational energy included) within 1 % of the
// work of gravity at a twentieth of the critical time step.
TYPED_TEST(Clump, DropOnFloorConservesMomentumAndEnergy)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  drop_model(sim, 0.0, 0.0, 0.05);
  const double      m              = sim.clumps.mass[0];
  const Vector<dim> p0             = m * sim.clumps.velocity[0];
  const double      e0             = sim.energy().kinetic;
  std::size_t       touching_steps = 0;
  double            worst_rigidity = 0;
  const Vector<dim> impulse        = run_counting_impulse(sim, 0.15, touching_steps, worst_rigidity);
  EXPECT_GT(touching_steps, 100u);
  const Vector<dim> dp = m * sim.clumps.velocity[0] - p0;
  EXPECT_LT((dp - impulse).norm(), 1e-9 * impulse.norm());
  EXPECT_EQ(sim.linear_momentum(), m * sim.clumps.velocity[0]);
  EXPECT_LT(worst_rigidity, 1e-12);
  const auto   e       = sim.energy();
  const double balance = e.kinetic + e.strain - (e0 + e.body_work + e.wall_work);
  EXPECT_LT(std::abs(balance), 1e-2 * e.body_work) << "kinetic " << e.kinetic << ", strain " << e.strain
                                                   << ", initial " << e0 << ", gravity work " << e.body_work;
}

// A clump dropped on a floor with friction and local damping comes to rest on
// it: at rest the floor carries the clump's weight and no moment is left
// about its centroid; its pebbles keep their distances throughout.
TYPED_TEST(Clump, DropOnFloorComesToRest)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  drop_model(sim, 0.4, 0.3);
  const double m              = sim.clumps.mass[0];
  std::size_t  touching_steps = 0;
  double       worst_rigidity = 0;
  run_counting_impulse(sim, dim == 2 ? 2.0 : 0.6, touching_steps, worst_rigidity);
  EXPECT_GT(touching_steps, 1000u);
  EXPECT_LT(worst_rigidity, 1e-12);
  EXPECT_GE(sim.walls[0].n_contacts, dim == 2 ? 2u : 3u) << "at rest on its pebbles";
  EXPECT_LT(sim.clumps.velocity[0].norm(), 1e-4);
  EXPECT_LT(sim.clumps.spin[0].norm(), 0.1);
  const double weight = m * 9.81;
  EXPECT_NEAR(sim.walls[0].force[up<dim>] / -weight, 1.0, 1e-3);
  EXPECT_LT(sim.clumps.force[0].norm(), 1e-3 * weight);
  EXPECT_LT(sim.clumps.moment[0].norm(), 1e-3 * weight * 1e-3);
  EXPECT_GT(sim.energy().slip, 0.0);
}

// A clump of one pebble with the exact mass properties of its ball moves as
// that ball: the same path through a bounce and roll on the floor, with local
// damping, to rounding.
TYPED_TEST(Clump, OnePebbleClumpMovesAsItsBall)
{
  constexpr int           dim = TypeParam::value;
  const double            r   = 1e-3;
  SimulationSettings<dim> s;
  s.gravity[up<dim>] = -9.81;
  s.local_damping    = 0.2;
  s.time_step        = 2e-6;
  Vector<dim> x      = Vector<dim>::Zero();
  x[up<dim>]         = 3e-3;
  MassProperties<dim> given;
  given.volume = Dimension<dim>::volume(r);
  given.inertia.setIdentity();
  given.inertia *= Dimension<dim>::inertia(given.volume, r);
  const ClumpTemplate<dim> one({{Vector<dim>::Zero(), r}}, given);

  Simulation<dim> ball(s), clump(s);
  for (auto *sim : {&ball, &clump})
    {
      sim->materials = {linear_material(2e4, 1e4, 0.4)};
      sim->walls     = {floor_wall<dim>(0.05, 0)};
    }
  const std::size_t i           = ball.particles.add(x, r, 2630, 0, 1);
  ball.particles.velocity[i][0] = 0.1;
  ball.particles.spin[i]        = Rotation<dim>::Constant(-40.0);
  const std::size_t c           = clump.add_clump(one, x, RigidRotation<dim>::identity(), 0, 2630);
  clump.clumps.velocity[c][0]   = 0.1;
  clump.clumps.set_spin(c, Rotation<dim>::Constant(-40.0));
  EXPECT_NEAR(clump.clumps.mass[c] / ball.particles.mass[i], 1.0, 1e-15);
  ball.initialize();
  clump.initialize();
  std::size_t touching_steps = 0;
  for (int k = 0; k < 40000; ++k)
    {
      ball.step();
      clump.step();
      touching_steps += ball.walls[0].n_contacts > 0;
    }
  EXPECT_GT(touching_steps, 100u); // bounces
  EXPECT_LT((clump.clumps.position[c] - ball.particles.position[i]).norm(), 1e-9 * r);
  EXPECT_LT((clump.clumps.velocity[c] - ball.particles.velocity[i]).norm(),
            1e-8 * ball.particles.velocity[i].norm() + 1e-12);
  EXPECT_LT((clump.clumps.spin[c] - ball.particles.spin[i]).norm(),
            1e-8 * ball.particles.spin[i].norm() + 1e-9);
  EXPECT_NEAR(clump.energy().damping, ball.energy().damping, 1e-8 * ball.energy().damping);
}

namespace
{
  /// Balls of random radii on a jittered lattice in a box, with random
  /// velocities and spins, and groups.
  template <int dim>
  void ball_box(Simulation<dim> &sim, const int per_side, const double gravity = 9.81)
  {
    const double            r = 1e-3;
    SimulationSettings<dim> s;
    s.gravity[up<dim>] = -gravity;
    s.local_damping    = 0.1;
    s.reorder_interval = 1;
    sim.set_settings(s);
    const double k = dim == 2 ? 1e6 : 1e5;
    sim.materials  = {linear_material(k, k, 0.5, 0.1)};
    std::mt19937                           rng(dim == 2 ? 11 : 12);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::uint64_t                          id      = 0;
    const double                           spacing = 2.6 * r;
    for (int a = 0; a < per_side; ++a)
      for (int b = 0; b < per_side; ++b)
        for (int c = 0; c < (dim == 2 ? 1 : per_side); ++c)
          {
            Vector<dim> x;
            x[0] = spacing * (a + 0.6);
            x[1] = spacing * (b + 0.6);
            if constexpr (dim == 3)
              x[2] = spacing * (c + 0.6);
            const auto i = sim.particles.add(x, r * (0.8 + 0.2 * unit(rng)), 2630, 0, ++id);
            for (int d = 0; d < dim; ++d)
              sim.particles.velocity[i][d] = 1.0 * (2 * unit(rng) - 1);
            for (int q = 0; q < n_rotations<dim>; ++q)
              sim.particles.spin[i][q] = 50 * (2 * unit(rng) - 1);
            sim.particles.groups[i] = a % 2 ? 1u : 2u;
          }
    sim.walls = box_walls<dim>(Vector<dim>::Zero(), Vector<dim>::Constant(spacing * per_side), 0);
  }

  /// Two overlapping pebbles, the second smaller.
  template <int dim>
  ClumpTemplate<dim> pair_template()
  {
    return ClumpTemplate<dim>({{Vector<dim>::Zero(), 1.0}, {Vector<dim>::Unit(0) * 0.9, 0.7}});
  }
} // namespace

// Balls replaced by clumps of their volume: the total mass, the centroid of
// the mass and the linear momentum stay (to rounding), each clump takes its
// ball's centre, mass and groups, and the same seed gives the same
// orientations; only the chosen balls are replaced.
TYPED_TEST(Clump, ReplacingBallsKeepsMassAndCentroid)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  ball_box(sim, dim == 2 ? 10 : 5);
  const std::size_t n      = sim.particles.size();
  auto              totals = [](const Simulation<dim> &s) {
    double      m     = 0;
    Vector<dim> first = Vector<dim>::Zero();
    for (std::size_t i = 0; i < s.particles.size(); ++i)
      if (!s.particles.in_clump(i))
        {
          m += s.particles.mass[i];
          first += s.particles.mass[i] * s.particles.position[i];
        }
    for (std::size_t c = 0; c < s.clumps.size(); ++c)
      {
        m += s.clumps.mass[c];
        first += s.clumps.mass[c] * s.clumps.position[c];
      }
    return std::pair{m, Vector<dim>(first / m)};
  };
  const auto        before   = totals(sim);
  const Vector<dim> momentum = sim.linear_momentum();
  EXPECT_EQ(sim.total_mass(), before.first);
  std::vector<Vector<dim>> centres = sim.particles.position;
  std::vector<double>      masses  = sim.particles.mass;

  // Half of them first (group 0 bit), then the rest.
  const std::size_t first_half = sim.replace_balls_by_clumps(pair_template<dim>(), 7,
                                                             [](const ParticleStore<dim> &p, std::size_t i) {
                                                               return (p.groups[i] & 1u) != 0;
                                                             });
  EXPECT_GT(first_half, 0u);
  EXPECT_LT(first_half, n);
  EXPECT_EQ(sim.clumps.size(), first_half);
  const std::size_t rest = sim.replace_balls_by_clumps(pair_template<dim>(), 8);
  EXPECT_EQ(first_half + rest, n);
  EXPECT_EQ(sim.particles.size(), 2 * n);
  const auto after = totals(sim);
  EXPECT_NEAR(after.first / before.first, 1.0, 1e-13);
  EXPECT_LT((after.second - before.second).norm(), 1e-15);
  EXPECT_LT((sim.linear_momentum() - momentum).norm(), 1e-13 * momentum.norm());
  EXPECT_NEAR(sim.total_mass() / before.first, 1.0, 1e-13);
  std::size_t in_place = 0;
  for (std::size_t c = 0; c < sim.clumps.size(); ++c)
    for (std::size_t i = 0; i < n; ++i)
      if (sim.clumps.position[c] == centres[i] && std::abs(sim.clumps.mass[c] / masses[i] - 1) < 1e-13)
        ++in_place;
  EXPECT_EQ(in_place, n);
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    EXPECT_NE(sim.particles.groups[i], 0u);

  // The same seed, the same orientations.
  Simulation<dim> again;
  ball_box(again, dim == 2 ? 10 : 5);
  again.replace_balls_by_clumps(pair_template<dim>(), 7, [](const ParticleStore<dim> &p, std::size_t i) {
    return (p.groups[i] & 1u) != 0;
  });
  again.replace_balls_by_clumps(pair_template<dim>(), 8);
  ASSERT_EQ(again.particles.position.size(), sim.particles.position.size());
  EXPECT_EQ(again.particles.position, sim.particles.position);
  EXPECT_EQ(again.particles.id, sim.particles.id);

  // It runs: the clumps settle without their pebbles ever pairing up.
  sim.initialize();
  sim.run(500);
  for (std::size_t k = 0; k < sim.contacts().size(); ++k)
    {
      const auto i = sim.contacts().pairs.row_of[k], j = sim.contacts().pairs.column[k];
      EXPECT_FALSE(sim.particles.clump[i] == sim.particles.clump[j]);
    }
  EXPECT_LT(rigidity_error(sim), 1e-12);
  EXPECT_GT(sim.n_touching(), 0u);
}

// Clumps removed with their pebbles (an assembly cut, a tunnel dug out):
// the mass goes by what they weighed, the other clumps keep their state bit
// for bit and go on moving rigidly; bad indices change nothing.
TYPED_TEST(Clump, RemovingClumpsKeepsTheOthers)
{
  constexpr int   dim = TypeParam::value;
  Simulation<dim> sim;
  ball_box(sim, dim == 2 ? 10 : 5);
  sim.replace_balls_by_clumps(pair_template<dim>(), 7, [](const ParticleStore<dim> &p, std::size_t i) {
    return (p.groups[i] & 1u) != 0;
  });
  sim.initialize();
  sim.run(300);
  ASSERT_GT(sim.clumps.size(), 3u);
  std::size_t ball = 0;
  while (sim.particles.in_clump(ball))
    ++ball;
  const std::size_t n = sim.particles.size(), n_clumps = sim.clumps.size();
  const double      mass_before = sim.total_mass();
  EXPECT_THROW(sim.remove_bodies({n_clumps}), std::invalid_argument);
  EXPECT_THROW(sim.remove_bodies({0, 0}), std::invalid_argument);
  EXPECT_THROW(sim.remove_bodies({}, {sim.clumps.pebble_index[0]}), std::invalid_argument);
  EXPECT_EQ(sim.particles.size(), n);
  EXPECT_EQ(sim.clumps.size(), n_clumps);

  // Every other clump and one ball go.
  std::vector<std::size_t> gone;
  double                   expected = sim.particles.mass[ball];
  std::size_t              pebbles  = 0;
  for (std::size_t c = 0; c < n_clumps; c += 2)
    {
      gone.push_back(c);
      expected += sim.clumps.mass[c];
      pebbles += sim.clumps.pebble_start[c + 1] - sim.clumps.pebble_start[c];
    }
  const auto before = sim.clumps;
  EXPECT_EQ(sim.remove_bodies(gone, {ball}), expected);
  EXPECT_EQ(sim.particles.size(), n - pebbles - 1);
  EXPECT_EQ(sim.clumps.size(), n_clumps - gone.size());
  EXPECT_NEAR(sim.total_mass(), mass_before - expected, 1e-12 * mass_before);
  for (std::size_t c = 1, k = 0; c < n_clumps; c += 2, ++k)
    {
      EXPECT_EQ(sim.clumps.id[k], before.id[c]);
      EXPECT_EQ(sim.clumps.position[k], before.position[c]);
      EXPECT_EQ(sim.clumps.velocity[k], before.velocity[c]);
      EXPECT_EQ(sim.clumps.angular_momentum[k], before.angular_momentum[c]);
      for (std::uint32_t q = sim.clumps.pebble_start[k]; q < sim.clumps.pebble_start[k + 1]; ++q)
        EXPECT_EQ(sim.particles.clump[sim.clumps.pebble_index[q]], k);
    }
  // It goes on: the others stay rigid, their pebbles never pair up.
  sim.run(300);
  EXPECT_LT(rigidity_error(sim), 1e-12);
  for (std::size_t k = 0; k < sim.contacts().size(); ++k)
    {
      const auto i = sim.contacts().pairs.row_of[k], j = sim.contacts().pairs.column[k];
      EXPECT_FALSE(sim.particles.in_clump(i) && sim.particles.clump[i] == sim.particles.clump[j]);
    }
}

namespace
{
  /// Clump state of a model, for bit comparisons.
  template <int dim>
  void expect_same_clumps(const Simulation<dim> &a, const Simulation<dim> &b)
  {
    ASSERT_EQ(a.clumps.size(), b.clumps.size());
    ASSERT_EQ(a.particles.id, b.particles.id);
    EXPECT_EQ(a.particles.position, b.particles.position);
    EXPECT_EQ(a.particles.velocity, b.particles.velocity);
    EXPECT_EQ(a.particles.spin, b.particles.spin);
    EXPECT_EQ(a.clumps.position, b.clumps.position);
    EXPECT_EQ(a.clumps.velocity, b.clumps.velocity);
    EXPECT_EQ(a.clumps.spin, b.clumps.spin);
    EXPECT_EQ(a.clumps.angular_momentum, b.clumps.angular_momentum);
    std::size_t different = 0;
    for (std::size_t c = 0; c < a.clumps.size(); ++c)
      if constexpr (dim == 2)
        different += a.clumps.orientation[c] != b.clumps.orientation[c];
      else
        different += !(a.clumps.orientation[c].coeffs() == b.clumps.orientation[c].coeffs());
    EXPECT_EQ(different, 0u);
    EXPECT_EQ(a.time(), b.time());
    EXPECT_EQ(a.n_rebuilds(), b.n_rebuilds());
    const auto ea = a.energy(), eb = b.energy();
    EXPECT_EQ(ea.kinetic, eb.kinetic);
    EXPECT_EQ(ea.strain, eb.strain);
    EXPECT_EQ(ea.damping, eb.damping);
    EXPECT_EQ(ea.body_work, eb.body_work);
    EXPECT_EQ(ea.slip, eb.slip);
  }

  template <int dim>
  Simulation<dim> clump_box(const int per_side, const int n_threads, const std::size_t n_steps)
  {
    ThreadCount     threads(n_threads);
    Simulation<dim> sim;
    ball_box(sim, per_side);
    sim.replace_balls_by_clumps(asymmetric_template<dim>(), 3);
    sim.initialize();
    sim.run(n_steps);
    return sim;
  }
} // namespace

// 1 and 2 threads give the same bits, with more clumps than a reduction block
// (the clump sums run in blocks on several threads).
TYPED_TEST(Clump, OneAndTwoThreadsGiveIdenticalResults)
{
  constexpr int dim      = TypeParam::value;
  const int     per_side = dim == 2 ? 46 : 13; // 2116 and 2197 clumps
  const auto    one      = clump_box<dim>(per_side, 1, 100);
  const auto    two      = clump_box<dim>(per_side, 2, 100);
  EXPECT_GT(one.clumps.size(), reduction_block);
  EXPECT_GT(one.n_touching(), 20u);
  EXPECT_GT(one.energy().dashpot, 0.0); // they collided
  EXPECT_GT(one.n_rebuilds(), 2u);
  expect_same_clumps(one, two);
}

// A run with clumps restarted from a checkpoint continues bit for bit.
TYPED_TEST(Clump, RestartContinuesBitForBit)
{
  constexpr int  dim  = TypeParam::value;
  const fs::path file = fs::temp_directory_path() /
                        ("demfem_clump_checkpoint_" + std::to_string(dim) + ".bin");
  const auto straight = clump_box<dim>(dim == 2 ? 10 : 5, 1, 1200);
  auto       first    = clump_box<dim>(dim == 2 ? 10 : 5, 1, 500);
  first.save_checkpoint(file.string());
  Simulation<dim> restarted;
  restarted.restore_checkpoint(file.string());
  restarted.run(700);
  EXPECT_GT(straight.energy().dashpot, 0.0); // they collided
  expect_same_clumps(straight, restarted);
  fs::remove(file);
}

// The pebbles of one clump are never bonded together; other pairs are.
TEST(ClumpBonds, NoBondWithinAClump)
{
  Simulation<2> sim;
  ball_box(sim, 6, 0.0);
  sim.replace_balls_by_clumps(pair_template<2>(), 1);
  sim.initialize();
  ContactBondParameters p;
  p.normal_strength.mean = p.shear_strength.mean = 1.0;
  BondSelection<2> all;
  all.gap             = 1e-3;
  const std::size_t n = sim.install_contact_bonds(p, all);
  EXPECT_GT(n, 0u);
  for (std::size_t b = 0; b < sim.bonds().size(); ++b)
    EXPECT_NE(sim.particles.clump[sim.bonds().particle_i[b]], sim.particles.clump[sim.bonds().particle_j[b]]);
}

// Snapshots carry each pebble's clump (-1 for a free particle), for ParaView.
TEST(ClumpSnapshot, CarriesTheClumpOfEachPebble)
{
  Simulation<3> sim;
  ball_box(sim, 2);
  sim.replace_balls_by_clumps(pair_template<3>(), 1,
                              [](const ParticleStore<3> &p, std::size_t i) { return p.id[i] <= 4; });
  const fs::path dir = fs::temp_directory_path() / "demfem_clump_snapshot";
  fs::remove_all(dir);
  io::SnapshotWriter<3> writer(dir.string());
  writer.write(sim.particles, 0.0, 0);
  std::ifstream     in(writer.xdmf_path());
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("Attribute Name=\"clump\""), std::string::npos);
  EXPECT_NE(text.str().find(":/clump"), std::string::npos);
  fs::remove_all(dir);
}
