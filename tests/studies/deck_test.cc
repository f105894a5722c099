// Decks: every deck in studies/ reads, and bad decks fail with file, section,
// key and what was expected.
#include <studies/calibration/calibration.h>
#include <studies/generic/generic_study.h>
#include <studies/study_runner.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

namespace fs = std::filesystem;

namespace
{
  /// A deck in a temporary folder of this process.
  std::string write_deck(const std::string &name, const std::string &text)
  {
    return study_test::write_temp_file(name, text);
  }

  const std::string &minimal = study_test::minimal_generic_deck;

  std::string error_of(const std::string &file) { return study_test::deck_load_error(file); }
} // namespace

// Every deck of studies/ reads: a study deck as a study, a calibration deck
// as a calibration (the sections a calibration wrote, calibrated*.prm, are
// parts to include, tested in calibration_test.cc).
TEST(Deck, EveryStudyDeckReads)
{
  std::size_t n = 0, calibrations = 0;
  for (const auto &entry : fs::recursive_directory_iterator(DEMFEM_SOURCE_DIR "/studies"))
    if (entry.path().extension() == ".prm" && entry.path().filename().string().rfind("calibrated", 0) != 0)
      {
        SCOPED_TRACE(entry.path().string());
        if (study_test::read(entry.path()).find("\nsubsection calibration\n") != std::string::npos)
          {
            EXPECT_NO_THROW(studies::calibration::read_settings(entry.path().string()));
            ++calibrations;
          }
        else
          EXPECT_NO_THROW(studies::load_deck(entry.path().string()));
        ++n;
      }
  EXPECT_GE(n, 1u);
  EXPECT_GE(calibrations, 2u);
}

TEST(Deck, OutOfRangeValueNamesFileSectionAndKey)
{
  const auto file = write_deck("range.prm",
                               minimal + "subsection simulation\n  set local damping = 1.5\nend\n");
  const auto what = error_of(file);
  EXPECT_NE(what.find(file), std::string::npos) << what;
  EXPECT_NE(what.find("section 'simulation'"), std::string::npos) << what;
  EXPECT_NE(what.find("local damping"), std::string::npos) << what;
  EXPECT_NE(what.find("1.5"), std::string::npos) << what;
}

TEST(Deck, UnknownKeyIsAnError)
{
  const auto file = write_deck("unknown.prm",
                               minimal + "subsection simulation\n  set local dampng = 0.5\nend\n");
  const auto what = error_of(file);
  EXPECT_NE(what.find("local dampng"), std::string::npos) << what;
  EXPECT_NE(what.find("section 'simulation'"), std::string::npos) << what;
}

TEST(Deck, WrongVectorLengthSaysWhatWasExpected)
{
  const auto file = write_deck("gravity.prm",
                               minimal + "subsection simulation\n  set gravity = 0, 0, -9.81\nend\n");
  const auto what = error_of(file);
  EXPECT_NE(what.find(file), std::string::npos) << what;
  EXPECT_NE(what.find("section 'simulation'"), std::string::npos) << what;
  EXPECT_NE(what.find("gravity"), std::string::npos) << what;
  EXPECT_NE(what.find("length 2...2"), std::string::npos) << what;
}

TEST(Deck, UndefinedMaterialNameIsReported)
{
  const auto file   = write_deck("material.prm", R"(
set materials = sand
subsection material sand
  set density = 2600
end
subsection particles
  set count = 10
  set region = 0, 0; 0.1, 0.1
  set material = clay
end
)");
  auto       loaded = studies::load_deck(file);
  try
    {
      studies::run_generic_study<2>(*loaded.deck, loaded.setup);
      FAIL() << "an undefined material was accepted";
    }
  catch (const studies::DeckError &e)
    {
      const std::string what = e.what();
      EXPECT_NE(what.find("section 'particles'"), std::string::npos) << what;
      EXPECT_NE(what.find("key 'material'"), std::string::npos) << what;
      EXPECT_NE(what.find("clay"), std::string::npos) << what;
      EXPECT_NE(what.find("sand"), std::string::npos) << what;
    }
}

TEST(Deck, MissingFileIsReported)
{
  const auto what = error_of("/nonexistent/deck.prm");
  EXPECT_NE(what.find("/nonexistent/deck.prm"), std::string::npos) << what;
}

// docs/parameters/ is generated from the declarations (scripts/update_docs.sh);
// this fails when a declaration changed and the reference was not regenerated.
TEST(Deck, ParameterReferenceInDocsIsCurrent)
{
  std::vector<std::tuple<std::string, int, std::string>> references;
  for (const auto &entry : studies::study_registry())
    for (const int dim : entry.dimensions())
      references.emplace_back(entry.name, dim, entry.reference_file(dim));
  for (const auto &[study, dim, name] : references)
    {
      std::ostringstream now;
      studies::print_parameter_reference(now, dim, false, study);
      const std::string  file = std::string(DEMFEM_SOURCE_DIR) + "/docs/parameters/" + name;
      std::ifstream      in(file);
      std::ostringstream stored;
      stored << in.rdbuf();
      EXPECT_EQ(now.str(), stored.str()) << file << " is out of date: run scripts/update_docs.sh";
    }
  // and no reference of a study or dimension the registry no longer has
  for (const auto &file : fs::directory_iterator(DEMFEM_SOURCE_DIR "/docs/parameters"))
    EXPECT_TRUE(std::any_of(references.begin(), references.end(),
                            [&](const auto &r) { return std::get<2>(r) == file.path().filename().string(); }))
        << file.path() << " belongs to no study of the registry";
}

// A compression test names its dimension: biaxial is 2D, triaxial 3D.
TEST(Deck, CompressionStudyOfTheWrongDimensionIsAnError)
{
  const auto file = write_deck("triaxial_2d.prm", "set study = triaxial\nset dimension = 2\n" + minimal);
  const auto what = error_of(file);
  EXPECT_NE(what.find(file), std::string::npos) << what;
  EXPECT_NE(what.find("study"), std::string::npos) << what;
  EXPECT_NE(what.find("'biaxial'"), std::string::npos) << what;
}
