// The 3D direct shear study at full size (the deck of studies/direct_shear_3d):
// in equilibrium after consolidation the measurement spheres' stress agrees
// with the lid's within 5 %. A reduced specimen holds too few spheres for
// that (each measurement sphere of the full study holds some 35).
#include <studies/study_runner.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

using namespace study_test;

TEST(DirectShear3DFullSize, MeasurementSpheresAgreeWithTheLid)
{
  const fs::path dir = fresh_dir("direct_shear_3d_full");
  write_deck_with(DEMFEM_SOURCE_DIR "/studies/direct_shear_3d/direct_shear_3d.prm", dir / "deck.in.prm",
                  {{"normal stresses", "100e3, 300e3"},
                   {"shear displacement", "2e-5"},
                   // No figures: an entry after the deck's own in its section.
                   {"output directory", dir.string() + "\n  set plots = false"}});
  ASSERT_EQ(studies::run_deck((dir / "deck.in.prm").string()), 0);
  const auto summary = read(dir / "summary.json");
  const auto sigma   = values(summary, "normal stress [Pa]");
  const auto circle  = values(summary, "circle normal stress after consolidation [Pa]");
  ASSERT_EQ(circle.size(), 2u) << summary;
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_NEAR(circle[k], sigma[k], 0.05 * sigma[k]);
}
