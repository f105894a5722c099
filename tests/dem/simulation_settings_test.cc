// Settings changed between steps, as the stages of a test change them.
#include "model_helpers.h"

#include <gtest/gtest.h>

using namespace dem;
using namespace dem::testing;

// A free disc at rest: no motion while gravity is off; once gravity is
// switched on, central differences give the exact free-fall velocity and drop
// of their staggered grid: after n steps v = g n dt and, the position moving
// first with the velocity of the step before, x = g dt^2 n (n - 1) / 2.
TEST(SimulationSettings, GravitySwitchedOnBetweenSteps)
{
  SimulationSettings<2> s;
  s.time_step = 1e-4;
  Simulation<2> sim(s);
  sim.materials = {linear_material(1e5, 1e5, 0.5)};
  sim.particles.add(Vector<2>(0, 1), 1e-2, 2630, 0, 1);
  sim.initialize();
  sim.run(100);
  EXPECT_EQ(sim.particles.position[0][1], 1.0);

  s.gravity = Vector<2>(0, -9.81);
  sim.set_settings(s);
  const int n = 200;
  sim.run(n);
  const double t = n * 1e-4;
  EXPECT_NEAR(sim.particles.velocity[0][1], -9.81 * t, 1e-12);
  EXPECT_NEAR(sim.particles.position[0][1], 1.0 - 0.5 * 9.81 * 1e-8 * n * (n - 1), 1e-12);
}

// The contact law and the Verlet skin shape the neighbour lists and the force
// model: they cannot change once the model is initialized.
TEST(SimulationSettings, ContactLawAndSkinAreFixedAfterInitialize)
{
  Simulation<3> sim;
  sim.materials = {linear_material(1e5, 1e5, 0.5)};
  sim.particles.add(Vector<3>(0, 0, 1), 1e-2, 2630, 0, 1);
  auto s      = sim.settings();
  s.time_step = 1e-4;
  sim.set_settings(s); // before initialize(): anything goes
  sim.initialize();
  s.contact_law = "hertz";
  EXPECT_THROW(sim.set_settings(s), std::logic_error);
  s      = sim.settings();
  s.skin = 1e-3;
  EXPECT_THROW(sim.set_settings(s), std::logic_error);
  s           = sim.settings();
  s.time_step = 2e-4;
  sim.set_settings(s);
  EXPECT_EQ(sim.time_step(), 2e-4);
}

// A time step with which the run cannot advance is refused before the first
// step: a fixed one below the floor, and an automatic one that a stiffness far
// beyond the particle's mass makes (sqrt(m / k) = 1.4e-16 s for a disc of
// 0.83 kg on a spring of 4e31 N/m). A fixed step above the critical estimate
// runs (with a warning).
TEST(SimulationSettings, ATimeStepTooSmallToAdvanceIsRefused)
{
  {
    SimulationSettings<2> s;
    s.time_step = 1e-16;
    Simulation<2> sim(s);
    sim.materials = {linear_material(1e5, 1e5, 0.5)};
    sim.particles.add(Vector<2>(0, 1), 1e-2, 2630, 0, 1);
    EXPECT_THROW(sim.initialize(), std::invalid_argument);
  }
  {
    Simulation<2> sim;
    sim.materials = {linear_material(1.6e32, 1.6e32, 0.5)};
    sim.particles.add(Vector<2>(0, 1), 1e-2, 2630, 0, 1);
    try
      {
        sim.initialize();
        ADD_FAILURE() << "a time step of " << sim.time_step() << " s was accepted";
      }
    catch (const std::invalid_argument &e)
      {
        EXPECT_NE(std::string(e.what()).find("below 1e-15 s"), std::string::npos) << e.what();
      }
  }
  {
    SimulationSettings<2> s;
    s.time_step = 1.0; // far above the critical 3.6e-3 s
    Simulation<2> sim(s);
    sim.materials = {linear_material(1e5, 1e5, 0.5)};
    sim.particles.add(Vector<2>(0, 1), 1e-2, 2630, 0, 1);
    ::testing::internal::CaptureStderr();
    sim.initialize();
    const std::string warning = ::testing::internal::GetCapturedStderr();
    EXPECT_NE(warning.find("the fixed time step 1 s is above the critical estimate"), std::string::npos)
        << warning;
  }
}
