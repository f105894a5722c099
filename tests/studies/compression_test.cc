// The biaxial and triaxial compression studies: servo confinement, the trends
// of dense and loose specimens, the critical state, rolling resistance.
#include <studies/study_runner.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace study_test;

namespace
{
  const fs::path small_deck   = DEMFEM_SOURCE_DIR "/tests/studies/decks/biaxial_2d_small.prm";
  const fs::path example_deck = DEMFEM_SOURCE_DIR "/studies/biaxial_2d/biaxial_linear.prm";

  /// Run `source` with entries replaced, into a fresh output directory; the
  /// summary.json of the run (of the sweep when the deck has one).
  std::string run(const fs::path &source, const std::string &name, std::map<std::string, std::string> replace,
                  const std::string &summary = "summary.json")
  {
    const fs::path dir          = fresh_dir(name);
    replace["output directory"] = dir.string();
    write_deck_with(source, dir / "deck.in.prm", replace);
    EXPECT_EQ(studies::run_deck((dir / "deck.in.prm").string()), 0);
    return read(dir / summary);
  }
} // namespace

// A dense specimen at two confining pressures: the side walls hold them on
// average within 0.2 % while the platens compress it, the peak strength grows
// with the pressure, the moduli and the friction angle are those of a disc assembly,
// and the specimen dilates.
TEST(Biaxial2D, DenseSpecimenUnderTwoPressures)
{
  const auto summary = run(small_deck, "biaxial_dense", {{"axial strain", "0.08"}});
  const auto sigma   = values(summary, "confining pressure [Pa]");
  const auto peak    = values(summary, "peak deviator stress [Pa]");
  const auto phi     = values(summary, "peak friction angle [deg]");
  const auto e50     = values(summary, "secant modulus E50 [Pa]");
  const auto nu      = values(summary, "poisson ratio");
  const auto psi     = values(summary, "dilatancy angle [deg]");
  const auto ev      = values(summary, "final volumetric strain");
  const auto inertia = values(summary, "inertial number");
  ASSERT_EQ(sigma.size(), 2u) << summary;
  ASSERT_EQ(phi.size(), 3u) << summary; // two tests and the envelope
  EXPECT_GT(peak[1], 2 * peak[0]);
  for (std::size_t k = 0; k < 2; ++k)
    {
      EXPECT_GT(phi[k], 20.0);
      EXPECT_LT(phi[k], 35.0);
      EXPECT_GT(e50[k], 1e7);
      EXPECT_LT(e50[k], 1e8); // below the contact stiffness per unit thickness
      EXPECT_GT(nu[k], 0.0);
      EXPECT_LT(nu[k], 0.5);
      EXPECT_GT(psi[k], 5.0);
      EXPECT_LT(ev[k], 0.0); // dilated
      EXPECT_LT(inertia[k], 1e-3);
    }
  EXPECT_GT(e50[1], e50[0]); // stiffer under more pressure
  // No lag of the servos: over the compression the side walls' stress is
  // the confining pressure on average within 0.2 %.
  const auto rows = all_rows(fs::temp_directory_path() / "demfem_biaxial_dense" / "confining_300kPa" /
                             "history.csv");
  double     sum = 0, count = 0;
  for (const auto &row : rows)
    if (row.at("axial strain [-]") > 0.004)
      {
        sum += row.at("lateral stress [Pa]");
        count += 1;
      }
  ASSERT_GT(count, 100);
  EXPECT_NEAR(sum / count, 300e3, 0.002 * 300e3);
}

// The example study's specimen at 100 kPa, dense and loose (a sweep of the
// consolidation friction, as two processes), to 25 % axial strain: the servo
// holds the confining pressure within 1 %, the dense specimen dilates and
// softens, the loose one contracts, and both end at the same critical-state
// friction angle within 2 degrees.
TEST(Biaxial2D, DenseAndLooseReachTheSameCriticalState)
{
  const auto sweep    = run(example_deck, "biaxial_dense_loose",
                            {{"confining pressures", "100e3"},
                             {"snapshots per test", "1"},
                             {"progress interval", "0"},
                             {"plots", "false"}},
                            "sweep.json");
  const auto servo    = values(sweep, "largest confining servo error");
  const auto ev       = values(sweep, "final volumetric strain");
  const auto peak     = values(sweep, "peak deviator stress [Pa]");
  const auto critical = values(sweep, "critical state deviator stress [Pa]");
  const auto phi_cs   = values(sweep, "critical state friction angle [deg]");
  const auto phi_p    = values(sweep, "peak friction angle [deg]");
  // Per run: one test and the envelope (NaN with one test: not matched).
  ASSERT_EQ(servo.size(), 2u) << sweep;
  ASSERT_EQ(phi_cs.size(), 2u) << sweep;
  for (const double e : servo)
    EXPECT_LT(e, 0.01);
  EXPECT_LT(ev[0], -0.01);                // dense: dilates
  EXPECT_LT(critical[0], 0.8 * peak[0]);  // ... and softens
  EXPECT_GT(ev[1], 0.005);                // loose: contracts
  EXPECT_GT(phi_p[0], phi_p[1] + 4);      // the dense peak is higher
  EXPECT_NEAR(phi_cs[0], phi_cs[1], 2.0); // the same critical state
}

// Rolling resistance (rrlinear, rolling friction 0.3) raises the friction
// angle of the same dense disc specimen.
TEST(Biaxial2D, RollingResistanceRaisesTheFrictionAngle)
{
  double phi[2] = {0, 0};
  int    k      = 0;
  for (const auto &[law, mu_r] :
       std::vector<std::pair<std::string, std::string>>{{"linear", "0"}, {"rrlinear", "0.3"}})
    {
      const auto summary = run(small_deck, "biaxial_rolling_" + law,
                               {{"contact law", law},
                                {"rolling friction", mu_r},
                                {"confining pressures", "100e3"},
                                {"axial strain", "0.08"}});
      const auto v       = values(summary, "peak friction angle [deg]");
      ASSERT_FALSE(v.empty()) << summary;
      phi[k++] = v[0];
    }
  EXPECT_GT(phi[1], phi[0] + 3) << "linear " << phi[0] << " deg, rrlinear " << phi[1] << " deg";
}

// The cubical triaxial test: the four side walls hold the confining pressure
// on average, the strains add up to the volume change of the box, and the
// dense specimen is stronger than the pressure alone and dilates.
TEST(Triaxial3D, CubicalSpecimenBetweenSixWalls)
{
  const fs::path deck    = DEMFEM_SOURCE_DIR "/tests/studies/decks/triaxial_3d_small.prm";
  const auto     summary = run(deck, "triaxial_cube", {});
  const auto     phi     = values(summary, "peak friction angle [deg]");
  const auto     ev      = values(summary, "final volumetric strain");
  const auto     e50     = values(summary, "secant modulus E50 [Pa]");
  ASSERT_EQ(phi.size(), 1u) << summary; // one test; no envelope from one circle
  EXPECT_GT(phi[0], 15.0);
  EXPECT_LT(phi[0], 45.0);
  EXPECT_GT(e50[0], 0.0);
  EXPECT_LT(ev[0], 0.0);
  const auto rows = all_rows(fs::temp_directory_path() / "demfem_triaxial_cube" / "confining_100kPa" /
                             "history.csv");
  ASSERT_GT(rows.size(), 50u);
  double sx = 0, sy = 0, count = 0;
  for (const auto &row : rows)
    {
      // (V0 - V) / V0 = 1 - (1 - e_x)(1 - e_y)(1 - e_a), exactly.
      const double product = (1 - row.at("lateral strain x [-]")) * (1 - row.at("lateral strain y [-]")) *
                             (1 - row.at("axial strain [-]"));
      EXPECT_NEAR(row.at("volumetric strain [-]"), 1 - product, 1e-9);
      EXPECT_NEAR(row.at("deviator stress [Pa]"),
                  row.at("axial stress [Pa]") -
                      0.5 * (row.at("lateral stress x [Pa]") + row.at("lateral stress y [Pa]")),
                  1e-6 * row.at("axial stress [Pa]"));
      if (row.at("axial strain [-]") > 0.004)
        {
          sx += row.at("lateral stress x [Pa]");
          sy += row.at("lateral stress y [Pa]");
          count += 1;
        }
    }
  EXPECT_NEAR(sx / count, 100e3, 0.003 * 100e3);
  EXPECT_NEAR(sy / count, 100e3, 0.003 * 100e3);
}

// The flexible membrane: after consolidation between walls, two chains of
// bonded discs loaded by the confining pressure take the side walls' place.
// The specimen's load on them is the pressure within 1 % while the platens
// compress it (in 99 % of the records; the few others are the chains' lag
// behind a sudden stress drop, within 2 %), no particle gets through, the
// specimen's area is the one the chains enclose (its porosity stays that of a
// dense packing), and the dense specimen dilates and bulges. (Seeds 1-4: the
// largest error 1.2, 0.5, 0.7 and 0.6 %; seed 1's is one record, at a 5 %
// drop of the axial stress, its next largest 0.5 %.)
TEST(Biaxial2D, FlexibleMembrane)
{
  const auto summary =
      run(small_deck, "biaxial_membrane",
          {{"confinement", "membrane"}, {"confining pressures", "100e3"}, {"axial strain", "0.15"}});
  EXPECT_NE(summary.find("\"confinement\": \"membrane\""), std::string::npos) << summary;
  const auto servo   = values(summary, "largest confining servo error");
  const auto escaped = values(summary, "particles outside the membrane at the end");
  const auto phi     = values(summary, "peak friction angle [deg]");
  const auto ev      = values(summary, "final volumetric strain");
  ASSERT_EQ(servo.size(), 1u) << summary;
  EXPECT_LT(servo[0], 0.02);
  EXPECT_EQ(escaped.at(0), 0.0);
  EXPECT_GT(phi.at(0), 15.0);
  EXPECT_LT(phi.at(0), 45.0);
  EXPECT_LT(ev.at(0), 0.0);
  const auto rows = all_rows(fs::temp_directory_path() / "demfem_biaxial_membrane" / "confining_100kPa" /
                             "history.csv");
  ASSERT_GT(rows.size(), 50u);
  std::size_t off_by_1_percent = 0;
  for (const auto &row : rows)
    {
      // The specimen's area is the polygon inside the chains: a dense disc
      // packing's porosity (0.16-0.18 here) throughout, not that of the box
      // the side walls left.
      EXPECT_GT(row.at("porosity [-]"), 0.12);
      EXPECT_LT(row.at("porosity [-]"), 0.25);
      EXPECT_NEAR(row.at("lateral stress [Pa]"), 100e3, 0.02 * 100e3);
      off_by_1_percent += std::abs(row.at("lateral stress [Pa]") - 100e3) > 0.01 * 100e3;
    }
  EXPECT_LE(off_by_1_percent, rows.size() / 100)
      << "records with the load on the chains off by more than 1 %";
  EXPECT_LT(rows.back().at("lateral strain [-]"), -0.05); // it bulges
}

// The cylindrical triaxial test: the confining cylinder's radial servo holds
// the pressure within 1 % while the platens compress the specimen, the
// specimen fills the cylinder at the porosity it was distributed to, its
// volume is the cylinder's throughout, and the dense specimen is stronger
// than the pressure alone and dilates.
TEST(Triaxial3D, CylindricalSpecimenInARadialServoCylinder)
{
  const fs::path deck    = DEMFEM_SOURCE_DIR "/tests/studies/decks/triaxial_3d_small.prm";
  const auto     summary = run(deck, "triaxial_cylinder", {{"specimen shape", "cylinder"}});
  EXPECT_NE(summary.find("\"specimen shape\": \"cylinder\""), std::string::npos);
  const auto porosity = values(summary, "specimen porosity after relaxation");
  ASSERT_EQ(porosity.size(), 1u) << summary;
  EXPECT_NEAR(porosity[0], 0.5, 0.01); // of the cylinder, not of its bounding box
  const auto phi   = values(summary, "peak friction angle [deg]");
  const auto ev    = values(summary, "final volumetric strain");
  const auto servo = values(summary, "largest confining servo error");
  ASSERT_EQ(phi.size(), 1u);
  EXPECT_GT(phi[0], 15.0);
  EXPECT_LT(phi[0], 45.0);
  EXPECT_LT(ev[0], 0.0);
  EXPECT_LT(servo[0], 0.01);
  const auto rows = all_rows(fs::temp_directory_path() / "demfem_triaxial_cylinder" / "confining_100kPa" /
                             "history.csv");
  ASSERT_GT(rows.size(), 50u);
  for (const auto &row : rows)
    {
      // The volume is the cylinder's, pi R^2 h (its bounding box's would give
      // 0.57): the consolidated porosity 0.45 and a little dilation.
      EXPECT_GT(row.at("porosity [-]"), 0.40);
      EXPECT_LT(row.at("porosity [-]"), 0.50);
      EXPECT_NEAR(row.at("deviator stress [Pa]"), row.at("axial stress [Pa]") - row.at("lateral stress [Pa]"),
                  1e-6 * row.at("axial stress [Pa]"));
      if (row.at("axial strain [-]") > 0.004)
        {
          EXPECT_NEAR(row.at("lateral stress [Pa]"), 100e3, 0.01 * 100e3);
        }
    }
}

// The true triaxial cube: with a b value the y walls hold
// sigma_y = sigma_x + b (sigma_z - sigma_x) while the platens load the
// specimen (b = 0.5 within 0.02 at the critical state, sigma_z > sigma_y >
// sigma_x); in plane strain the y walls stand still (zero y strain, to the
// last bit) and the x walls hold the confining pressure within 1 %. A
// cylinder has no y walls: asking for a b value there is an error naming the
// key.
TEST(Triaxial3D, TrueTriaxialBValueAndPlaneStrain)
{
  const fs::path deck     = DEMFEM_SOURCE_DIR "/tests/studies/decks/triaxial_3d_small.prm";
  const auto     b        = run(deck, "triaxial_b",
                                {{"intermediate stress", "b value"}, {"intermediate stress ratio", "0.5"}});
  const auto     measured = values(b, "intermediate stress ratio b at the critical state");
  ASSERT_EQ(measured.size(), 1u) << b;
  EXPECT_NEAR(measured[0], 0.5, 0.02);
  const auto last = last_row(fs::temp_directory_path() / "demfem_triaxial_b" / "confining_100kPa" /
                             "history.csv");
  EXPECT_GT(last.at("axial stress [Pa]"), last.at("lateral stress y [Pa]"));
  EXPECT_GT(last.at("lateral stress y [Pa]"), 1.2 * last.at("lateral stress x [Pa]"));

  const auto plane = run(deck, "triaxial_plane_strain", {{"intermediate stress", "plane strain"}});
  EXPECT_LT(values(plane, "largest confining servo error").at(0), 0.01) << plane;
  const auto rows = all_rows(fs::temp_directory_path() / "demfem_triaxial_plane_strain" / "confining_100kPa" /
                             "history.csv");
  ASSERT_GT(rows.size(), 50u);
  for (const auto &row : rows)
    EXPECT_EQ(row.at("lateral strain y [-]"), 0.0);
  EXPECT_LT(rows.back().at("lateral strain x [-]"), -0.02); // the specimen bulges along x instead

  const fs::path dir = fresh_dir("triaxial_cylinder_b");
  write_deck_with(deck, dir / "deck.in.prm",
                  {{"specimen shape", "cylinder"},
                   {"intermediate stress", "b value"},
                   {"output directory", dir.string()}});
  try
    {
      studies::run_deck((dir / "deck.in.prm").string());
      ADD_FAILURE() << "a b value for a cylinder was accepted";
    }
  catch (const studies::DeckError &e)
    {
      const std::string what = e.what();
      EXPECT_NE(what.find("intermediate stress"), std::string::npos) << what;
      EXPECT_NE(what.find("cylind"), std::string::npos) << what;
    }
}

// Cyclic loading of the dense specimen after consolidation. Stress control:
// the platens' servo reaches both deviator levels in every cycle within 1 %;
// the permanent strain accumulates at a falling rate, and the first (virgin)
// loop dissipates more than the later ones. Strain control: the loops span
// twice the amplitude, and the specimen is stiffer in small cycles than in
// large ones.
TEST(Biaxial2D, CyclicLoadingPerCycleResults)
{
  const std::map<std::string, std::string> common = {{"confining pressures", "100e3"},
                                                     {"cycles", "4"},
                                                     {"cycle period", "0.02"}};
  auto                                     with   = [&](std::map<std::string, std::string> extra) {
    extra.insert(common.begin(), common.end());
    return extra;
  };
  const auto stress =
      run(small_deck, "biaxial_cyclic_stress",
          with({{"loading", "cyclic stress"}, {"minimum deviator", "20e3"}, {"maximum deviator", "120e3"}}));
  auto cycles = [](const std::string &name) {
    return all_rows(fs::temp_directory_path() / ("demfem_" + name) / "confining_100kPa" / "cycles.csv");
  };
  const auto s = cycles("biaxial_cyclic_stress");
  ASSERT_EQ(s.size(), 4u) << stress;
  for (const auto &c : s)
    {
      EXPECT_NEAR(c.at("maximum deviator [Pa]"), 120e3, 0.01 * 120e3);
      EXPECT_NEAR(c.at("minimum deviator [Pa]"), 20e3, 0.01 * 120e3);
    }
  for (std::size_t k = 1; k < s.size(); ++k)
    {
      EXPECT_GT(s[k].at("accumulated axial strain [-]"), s[k - 1].at("accumulated axial strain [-]"));
      EXPECT_LT(s[k].at("damping ratio [-]"), s[0].at("damping ratio [-]"));
    }
  EXPECT_LT(s[3].at("accumulated axial strain [-]") - s[2].at("accumulated axial strain [-]"),
            s[1].at("accumulated axial strain [-]") - s[0].at("accumulated axial strain [-]"));

  double secant[2] = {0, 0};
  int    k         = 0;
  for (const char *amplitude : {"5e-4", "3e-3"})
    {
      const std::string name = std::string("biaxial_cyclic_strain_") + amplitude;
      run(small_deck, name, with({{"loading", "cyclic strain"}, {"strain amplitude", amplitude}}));
      const auto e = cycles(name);
      ASSERT_EQ(e.size(), 4u);
      for (const auto &c : e)
        EXPECT_NEAR(c.at("axial strain range [-]"), 2 * std::stod(amplitude), 0.01 * std::stod(amplitude));
      secant[k++] = e.back().at("secant modulus [Pa]");
    }
  EXPECT_GT(secant[0], 1.1 * secant[1]);
}

// Long cyclic runs are checkpointed: a run killed part way and restarted from
// its last checkpoint writes the same history and cycles, bit for bit, as the
// run that was never interrupted; with side walls and with the membrane (its
// chains, bonds and pressure come back from the checkpoint).
TEST(Biaxial2D, RestartFromACheckpointRepeatsTheRunBitForBit)
{
  for (const std::string confinement : {"walls", "membrane"})
    {
      SCOPED_TRACE(confinement);
      const std::map<std::string, std::string> cyclic = {
          {"confining pressures", "100e3"}, {"loading", "cyclic stress"}, {"cycles", "3"},
          {"cycle period", "0.02"},         {"minimum deviator", "20e3"}, {"maximum deviator", "120e3"},
          {"confinement", confinement}};
      run(small_deck, "biaxial_whole_" + confinement, cyclic);
      const fs::path whole = fs::temp_directory_path() / ("demfem_biaxial_whole_" + confinement);

      // The same run with checkpoints, killed as soon as the first is written.
      const fs::path dir = run_killed_and_restarted(small_deck, "biaxial_restarted_" + confinement, cyclic,
                                                    "5000");
      expect_same_results(whole, dir,
                          {"confining_100kPa/history.csv", "confining_100kPa/cycles.csv",
                           "confining_100kPa/fields.csv", "confining_100kPa/particles.xdmf"},
                          {"secant modulus of the last cycle [Pa]", "damping ratio of the last cycle",
                           "accumulated axial strain", "largest confining servo error"});
      for (const auto &entry : fs::directory_iterator(dir)) // done: no model checkpoint is left
        EXPECT_NE(entry.path().extension(), ".model") << entry.path();
    }
}

// Strain-controlled cycles on the cubical specimen (3D): the platens span
// twice the amplitude in every cycle, the side walls hold the confining
// pressure, and each loop dissipates energy (a positive damping ratio).
TEST(Triaxial3D, StrainControlledCycles)
{
  const fs::path deck = DEMFEM_SOURCE_DIR "/tests/studies/decks/triaxial_3d_small.prm";
  run(deck, "triaxial_cycles", {{"loading", "cyclic strain"}});
  const auto cycles = all_rows(fs::temp_directory_path() / "demfem_triaxial_cycles" / "confining_100kPa" /
                               "cycles.csv");
  ASSERT_EQ(cycles.size(), 2u);
  for (const auto &c : cycles)
    {
      EXPECT_NEAR(c.at("axial strain range [-]"), 2e-3, 2e-5);
      EXPECT_GT(c.at("damping ratio [-]"), 0.0);
      EXPECT_LT(c.at("damping ratio [-]"), 0.5);
      EXPECT_GT(c.at("secant modulus [Pa]"), 0.0);
      EXPECT_GT(c.at("maximum deviator [Pa]"), 0.0);
      EXPECT_LT(c.at("minimum deviator [Pa]"), 0.0); // extension below the confining pressure
    }
  const auto summary = read(fs::temp_directory_path() / "demfem_triaxial_cycles" / "summary.json");
  const auto servo   = values(summary, "largest confining servo error");
  ASSERT_EQ(servo.size(), 1u);
  EXPECT_LT(servo[0], 0.02);
}

// The overlaps in the summary against the closed form of a hexagonal packing
// of equal discs under an isotropic stress sigma: each contact carries f = 2
// sigma R / sqrt(3) (unit thickness), two springs k_n in series take the
// overlap 2 f / k_n, so the overlap over the radius is 4 sigma / (sqrt(3) k_n);
// the mean after consolidation is that within 6 % (the discs along the walls
// carry other forces) and grows with the pressure as linear springs do (to
// 1 %). The stiffness number is k_n / (sigma d).
TEST(Biaxial2D, OverlapRatiosOfAHexagonalPackingFollowTheStiffnessNumber)
{
  const auto summary = run(small_deck, "biaxial_hexagonal_overlaps",
                           {{"confinement", "walls\n  set packing = hexagonal"},
                            {"minimum radius", "0.5e-3"},
                            {"maximum radius", "0.5e-3"},
                            {"axial strain", "0.001"}});
  const auto kappa   = values(summary, "stiffness number k_n / (sigma d)");
  const auto mean    = values(summary, "mean overlap ratio after consolidation");
  const auto large   = values(summary, "largest overlap ratio after consolidation");
  ASSERT_EQ(mean.size(), 2u) << summary;
  ASSERT_EQ(kappa.size(), 2u) << summary;
  const double sigma[] = {100e3, 300e3};
  for (int k = 0; k < 2; ++k)
    {
      EXPECT_NEAR(kappa[k], 1e8 / (sigma[k] * 1e-3), 1e-9 * kappa[k]);
      const double closed = 4 * sigma[k] / (std::sqrt(3.0) * 1e8);
      EXPECT_NEAR(mean[k], closed, 0.06 * closed);
      EXPECT_GE(large[k], mean[k]);
    }
  EXPECT_NEAR(mean[1] / mean[0], 3.0, 0.03);
}
