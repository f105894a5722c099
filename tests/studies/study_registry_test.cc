// The study registry: one table from which the deck's choices, the usage text,
// print-parameters, list-studies and the parameter reference are made.
#include <studies/study_registry.h>
#include <studies/study_runner.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <set>
#include <sstream>

namespace
{
  /// What `demfem ARGS` prints on its standard output.
  std::string output_of(const std::string &args) { return study_test::run_demfem(args).first; }

  /// A deck choosing `study` in `dim` dimensions, with one material and
  /// every other entry at its default.
  std::string deck_of(const std::string &study, const int dim)
  {
    std::string name = study + "_" + std::to_string(dim) + "d.prm";
    std::replace(name.begin(), name.end(), ' ', '_');
    return study_test::write_temp_file(name,
                                       "set study = " + study + "\nset dimension = " + std::to_string(dim) +
                                           (studies::find_study(study)->needs_materials
                                                ? "\nset materials = sand\nsubsection material sand\nend\n"
                                                : "\nset materials = sand\n"));
  }
} // namespace

TEST(StudyRegistry, NamesAreUniqueAndEveryStudyRunsInSomeDimension)
{
  std::set<std::string> names;
  for (const auto &entry : studies::study_registry())
    {
      SCOPED_TRACE(entry.name);
      EXPECT_TRUE(names.insert(entry.name).second) << "registered twice";
      EXPECT_FALSE(entry.dimensions().empty());
      EXPECT_NE(entry.declare, nullptr);
      EXPECT_FALSE(entry.summary.empty());
      EXPECT_EQ(studies::find_study(entry.name), &entry);
    }
  EXPECT_EQ(studies::study_registry().front().name, "generic");
  EXPECT_EQ(studies::find_study("no such study"), nullptr);
}

TEST(StudyRegistry, DimensionsAndReferenceFilesFollowTheDrivers)
{
  const auto *shear = studies::find_study("direct shear");
  ASSERT_NE(shear, nullptr);
  EXPECT_EQ(shear->dimensions(), (std::vector<int>{2, 3}));
  EXPECT_EQ(shear->dimensions_text(), "2D, 3D");
  EXPECT_EQ(shear->reference_file(3), "direct_shear_3d.txt");
  EXPECT_EQ(studies::find_study("triaxial")->dimensions(), std::vector<int>{3});
  EXPECT_EQ(studies::find_study("site response")->dimensions_text(), "2D");
  EXPECT_EQ(studies::find_study("biaxial")->run(3), nullptr);
  EXPECT_EQ(studies::find_study("biaxial")->run(4), nullptr);
}

// The deck's 'study' entry takes exactly the registered names.
TEST(StudyRegistry, DeckChoiceListsEveryStudyAndNoOther)
{
  studies::Deck deck("(test)");
  studies::declare_top_level(deck);
  for (const auto &entry : studies::study_registry())
    EXPECT_NO_THROW(deck.prm().set("study", entry.name)) << entry.name;
  EXPECT_ANY_THROW(deck.prm().set("study", "slope sliding typo"));
  EXPECT_ANY_THROW(deck.prm().set("study", ""));
}

// Every study reads from a deck of defaults in each of its dimensions, its
// output directory is where the registry says, and a sweep can find it.
TEST(StudyRegistry, EveryStudyDeclaresItsOutputDirectoryWhereTheRegistrySays)
{
  for (const auto &entry : studies::study_registry())
    for (const int dim : entry.dimensions())
      {
        SCOPED_TRACE(entry.name + " " + std::to_string(dim) + "D");
        const auto loaded = studies::load_deck(deck_of(entry.name, dim));
        EXPECT_EQ(loaded.entry, &entry);
        EXPECT_EQ(loaded.setup.study, entry.name);
        EXPECT_EQ(loaded.setup.dimension, dim);
        EXPECT_TRUE(loaded.deck->declares({entry.output_section}, "output directory"));
      }
}

// A study chosen in a dimension it does not run in is refused before any work,
// naming the key, the study's dimensions and the studies that do run there.
TEST(StudyRegistry, StudyOfAnotherDimensionIsRefusedWithTheStudiesThatFit)
{
  for (const auto &[study, dim] : std::vector<std::pair<std::string, int>>{{"tunnel", 3}, {"biaxial", 3}})
    {
      SCOPED_TRACE(study);
      const std::string file = deck_of(study, dim);
      try
        {
          studies::load_deck(file);
          FAIL() << "accepted";
        }
      catch (const studies::DeckError &e)
        {
          const std::string what = e.what();
          EXPECT_NE(what.find(file), std::string::npos) << what;
          EXPECT_NE(what.find("key 'dimension'"), std::string::npos) << what;
          EXPECT_NE(what.find("2D for the " + study + " study"), std::string::npos) << what;
          EXPECT_NE(what.find("'triaxial'"), std::string::npos) << what;      // runs in 3D
          EXPECT_EQ(what.find("'site response'"), std::string::npos) << what; // does not
        }
    }
}

TEST(StudyRegistry, ReferenceOfAStudyInADimensionItLacksIsRefused)
{
  std::ostringstream out;
  EXPECT_THROW(studies::print_parameter_reference(out, 3, false, "slope"), std::invalid_argument);
  EXPECT_THROW(studies::print_parameter_reference(out, 2, false, "no such study"), std::invalid_argument);
}

// The executable's usage text, list-studies and print-parameters come from the table.
TEST(StudyRegistry, CommandLineListsEveryStudy)
{
  const std::string help = output_of("--help"), list = output_of("list-studies"),
                    references = output_of("list-studies --references");
  std::size_t lines            = 0;
  for (const auto &entry : studies::study_registry())
    {
      SCOPED_TRACE(entry.name);
      EXPECT_NE(help.find(entry.name), std::string::npos) << help;
      EXPECT_NE(list.find(entry.name + " "), std::string::npos) << list;
      EXPECT_NE(list.find(entry.summary), std::string::npos) << list;
      for (const int dim : entry.dimensions())
        {
          EXPECT_NE(references.find(entry.name + "\t" + std::to_string(dim) + "\t" +
                                    entry.reference_file(dim)),
                    std::string::npos)
              << references;
          ++lines;
        }
      // print-parameters picks the study's own dimension when it has one only
      std::ostringstream reference;
      studies::print_parameter_reference(reference, entry.dimensions().front(), false, entry.name);
      EXPECT_EQ(output_of("print-parameters --study \"" + entry.name + "\""), reference.str());
    }
  EXPECT_EQ(static_cast<std::size_t>(std::count(references.begin(), references.end(), '\n')), lines);
  EXPECT_EQ(output_of("print-parameters --study nonsense"), "");
  EXPECT_EQ(output_of("print-parameters --study triaxial --dim 2"), "");
}
