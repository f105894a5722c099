// Decks and particle files as a careless or hostile user writes them: each is
// refused with the file, the line or section and the key, before anything runs.
#include <dem/io/atomic_file.h>
#include <studies/generic/generic_study.h>
#include <studies/study_runner.h>
#include <tests/studies/study_test_helpers.h>

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace
{
  const std::string &minimal = study_test::minimal_generic_deck;

  std::string load_error(const std::string &file) { return study_test::deck_load_error(file); }

  /// The DeckError message of reading and running `file` ("" if it runs).
  std::string run_error(const std::string &file)
  {
    try
      {
        auto loaded = studies::load_deck(file);
        if (loaded.setup.dimension == 2)
          studies::run_generic_study<2>(*loaded.deck, loaded.setup);
        else
          studies::run_generic_study<3>(*loaded.deck, loaded.setup);
      }
    catch (const studies::DeckError &e)
      {
        return e.what();
      }
    return "";
  }

  using study_test::has;

  /// A generic 2D deck reading its particles from `csv`, the file's text.
  std::string deck_reading(const std::string &name, const std::string &csv, const std::string &extra = "")
  {
    const auto folder = study_test::fresh_dir("hostile_" + name);
    std::ofstream(folder / "particles.csv") << csv;
    const auto deck = folder / "deck.prm";
    std::ofstream(deck)
        << "set materials = sand\nsubsection material sand\n  set normal stiffness = 1e6\nend\n"
        << "subsection particles\n  set source = file\n  set file = particles.csv\n"
        << "  set material = sand\nend\n"
        << "subsection run\n  set maximum steps = 1\n  set output directory = " << (folder / "out").string()
        << "\nend\n"
        << extra;
    return deck.string();
  }
} // namespace

TEST(HostileDeck, ADeckThatIncludesItselfIsRefusedNamingTheFile)
{
  const auto folder = study_test::fresh_dir("hostile_include_self");
  const auto deck   = (folder / "self.prm").string();
  std::ofstream(deck) << minimal << "include self.prm\n";
  const auto what = load_error(deck);
  EXPECT_TRUE(has(what, deck + ", line 11")) << what;
  EXPECT_TRUE(has(what, "cycle")) << what;

  // a cycle through a second file
  std::ofstream(folder / "a.prm") << minimal << "include b.prm\n";
  std::ofstream(folder / "b.prm") << "include a.prm\n";
  const auto cycle = load_error((folder / "a.prm").string());
  EXPECT_TRUE(has(cycle, "b.prm, line 1")) << cycle;
  EXPECT_TRUE(has(cycle, "a.prm -> b.prm -> a.prm")) << cycle;
}

TEST(HostileDeck, IncludesNestTooDeepAreRefused)
{
  const auto folder = study_test::fresh_dir("hostile_include_deep");
  for (int k = 0; k < 40; ++k)
    std::ofstream(folder / ("d" + std::to_string(k) + ".prm")) << "include d" << k + 1 << ".prm\n";
  std::ofstream(folder / "d40.prm") << minimal;
  const auto what = load_error((folder / "d0.prm").string());
  EXPECT_TRUE(has(what, "nested more than 16")) << what;
}

TEST(HostileDeck, AnIncludedFileIsReadFromTheDecksFolderAndItsValuesMayBeOverridden)
{
  const auto folder = study_test::fresh_dir("hostile_include_ok");
  std::ofstream(folder / "base.prm") << minimal << "subsection simulation\n  set local damping = 0.7\nend\n";
  std::ofstream(folder / "deck.prm")
      << "include base.prm\nsubsection simulation\n  set local damping = 0.2\nend\n";
  const auto here = fs::current_path();
  fs::current_path("/"); // the include is found from the deck's folder, not the working one
  auto loaded = studies::load_deck((folder / "deck.prm").string());
  fs::current_path(here);
  loaded.deck->prm().enter_subsection("simulation");
  EXPECT_EQ(loaded.deck->prm().get_double("local damping"), 0.2);
  loaded.deck->prm().leave_subsection();

  // and an error in the included file names that file and its line
  std::ofstream(folder / "base.prm") << minimal << "subsection simulation\n  set local damping = 7\nend\n";
  const auto what = load_error((folder / "deck.prm").string());
  EXPECT_TRUE(has(what, (folder / "base.prm").string() + ", line 12, section 'simulation'")) << what;
}

TEST(HostileDeck, AKeyGivenTwiceWithTwoValuesIsRefused)
{
  const auto file = study_test::write_temp_file(
      "twice.prm",
      minimal + "subsection simulation\n  set local damping = 0.7\n  set local damping = 0.2\nend\n");
  const auto what = load_error(file);
  EXPECT_TRUE(has(what, file + ", line 13, section 'simulation', key 'local damping'")) << what;
  EXPECT_TRUE(has(what, "at line 12")) << what;

  // the same value twice is harmless
  const auto same = study_test::write_temp_file(
      "same.prm",
      minimal + "subsection simulation\n  set local damping = 0.7\n  set local damping = 0.7\nend\n");
  EXPECT_EQ(load_error(same), "");
}

TEST(HostileDeck, ASectionOpenedTwiceIsRefused)
{
  const auto file = study_test::write_temp_file("two_sections.prm",
                                                minimal +
                                                    "subsection material sand\n  set friction = 0.3\nend\n");
  const auto what = load_error(file);
  EXPECT_TRUE(has(what, file + ", line 11")) << what;
  EXPECT_TRUE(has(what, "'material sand' opened a second time (first at line 3)")) << what;
}

TEST(HostileDeck, BytesThatAreNotTextAreRefused)
{
  const auto file = study_test::write_temp_file("binary.prm", minimal + std::string("set \x01\x02 = 3\n"));
  const auto what = load_error(file);
  EXPECT_TRUE(has(what, file + ", line 11")) << what;
  EXPECT_TRUE(has(what, "0x01")) << what;
}

TEST(HostileDeck, AListedMaterialWithoutItsSectionIsRefused)
{
  std::string deck = minimal;
  deck.replace(deck.find("sand\n"), 5, "sand, clay\n");
  const auto what = load_error(study_test::write_temp_file("no_clay.prm", deck));
  EXPECT_TRUE(has(what, "key 'materials'")) << what;
  EXPECT_TRUE(has(what, "none for 'clay'")) << what;

  deck = minimal;
  deck.replace(deck.find("sand\n"), 5, "sand, sand\n");
  EXPECT_TRUE(has(load_error(study_test::write_temp_file("sand_twice.prm", deck)), "'sand' is given twice"));
}

TEST(HostileDeck, PhysicallyAbsurdNumbersAreRefusedNamingTheKey)
{
  const struct
  {
    std::string section, key, value;
  } cases[] = {{"material sand", "normal stiffness", "1e308"}, {"material sand", "density", "1e308"},
               {"material sand", "shear modulus", "1e308"},    {"simulation", "verlet skin", "1e300"},
               {"material sand", "friction", "1e-320"}, // a denormal
               {"simulation", "local damping", "1e-320"}};
  for (const auto &c : cases)
    {
      SCOPED_TRACE(c.key + " = " + c.value);
      std::string deck = minimal;
      if (c.section == "simulation")
        deck += "subsection simulation\n  set " + c.key + " = " + c.value + "\nend\n";
      else
        deck.replace(deck.find("end\n"), 0, "  set " + c.key + " = " + c.value + "\n");
      const auto  file = study_test::write_temp_file("absurd.prm", deck);
      std::string what = load_error(file);
      if (what.empty())
        what = run_error(file);
      EXPECT_TRUE(has(what, file)) << what;
      EXPECT_TRUE(has(what, "section '" + c.section + "'")) << what;
      EXPECT_TRUE(has(what, c.key)) << what;
    }
}

TEST(HostileDeck, ATimeStepTooSmallToAdvanceIsRefusedBeforeTheRun)
{
  const auto file = study_test::write_temp_file("tiny_step.prm",
                                                minimal +
                                                    "subsection simulation\n  set time step = 1e-20\nend\n");
  const auto what = run_error(file);
  EXPECT_TRUE(has(what, file)) << what;
  EXPECT_TRUE(has(what, "below 1e-15 s")) << what;
}

TEST(HostileDeck, ASpecimenTooLargeForTheMachineIsRefusedBeforeItIsGenerated)
{
  const auto deck = fs::path(DEMFEM_SOURCE_DIR) / "studies/triaxial_3d/triaxial_cylinder.prm";
  const auto what = study_test::deck_error_in(
      deck, "hostile_huge_specimen", {{"specimen height", "9e5"}, {"specimen width", "9e5"}, {"entry", ""}});
  EXPECT_TRUE(has(what, "section 'triaxial'")) << what;
  EXPECT_TRUE(has(what, "particles (about")) << what;
  EXPECT_TRUE(has(what, "specimen")) << what;
}

TEST(HostileDeck, BadParticleFilesAreRefusedNamingTheLineAndColumn)
{
  const std::string header = "x,y,radius,id\n";
  const struct
  {
    std::string name, rows, expected;
  } cases[] = {{"duplicate_id", "0.1,0.1,0.01,1\n0.2,0.1,0.01,1\n",
                "line 3, column 'id': id 1 already given at line 2"},
               {"hex", "0x10,0.1,0.01,1\n", "line 2, column 'x': expected a decimal number, got '0x10'"},
               {"too_many_cells", "0.1,0.1,0.01,1,7\n", "line 2: 5 cells, the header names 4 columns"},
               {"huge_id", "0.1,0.1,0.01,9007199254740993\n",
                "line 2, column 'id': expected an integer from 1 to 2^53"},
               {"infinite", "inf,0.1,0.01,1\n", "line 2, column 'x'"},
               {"huge", "1e308,0.1,0.01,1\n", "line 2, column 'x': expected a finite number"},
               {"nan", "0.1,nan,0.01,1\n", "line 2, column 'y'"},
               {"overlap", "0.1,0.1,0.01,1\n0.3,0.1,0.01,2\n0.101,0.1,0.01,3\n",
                "line 4: the particle overlaps the one at line 2 by 1.9 of the smaller radius"}};
  for (const auto &c : cases)
    {
      SCOPED_TRACE(c.name);
      const auto what = run_error(deck_reading(c.name, header + c.rows));
      EXPECT_TRUE(has(what, "particles.csv")) << what;
      EXPECT_TRUE(has(what, c.expected)) << what;
    }
  const auto twice = run_error(deck_reading("twice", "x,y,radius,x\n0.1,0.1,0.01,0.2\n"));
  EXPECT_TRUE(has(twice, "line 1: the column 'x' is named twice")) << twice;

  // outside the deck's domain: refused; outside the walls: a warning with the count
  const auto outside = run_error(deck_reading("outside", header + "0.1,0.1,0.01,1\n5,0.1,0.01,2\n",
                                              "subsection simulation\n  set domain = 0, 0; 1, 1\nend\n"));
  EXPECT_TRUE(has(outside, "line 3: the particle lies outside the 'domain'")) << outside;
}

TEST(HostileDeck, TemporariesOfKilledRunsAreRemovedAndThoseOfRunningOnesKept)
{
  const auto folder = study_test::fresh_dir("hostile_stale");
  fs::create_directories(folder / "snapshots");
  const auto dead = folder / "snapshots" / "particles_3.h5.tmp.2147483646"; // no such process
  const auto live = folder / ("summary.json.tmp." + std::to_string(::getpid()));
  const auto kept = folder / "history.csv";
  for (const auto &f : {dead, live, kept})
    std::ofstream(f) << "x";
  EXPECT_EQ(dem::io::remove_stale_temporaries(folder.string()), 1u);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(kept));
  EXPECT_EQ(dem::io::remove_stale_temporaries((folder / "missing").string()), 0u);
}

TEST(HostileDeck, ALabStudyThatDivergesWhilePreparingWritesASummarySayingSo)
{
  const auto  folder = study_test::fresh_dir("hostile_diverged_preparation");
  std::string deck = study_test::read(fs::path(DEMFEM_SOURCE_DIR) / "studies/biaxial_2d/biaxial_linear.prm");
  // a fixed time step sixty times the critical one throws the grains out at once
  deck.replace(deck.find("  set local damping = 0.7"), 0, "  set time step = 1e-4\n");
  const auto file = folder / "deck.prm";
  std::ofstream(file) << deck;
  study_test::write_deck_with(file, file,
                              {{"specimen width", "10e-3"},
                               {"specimen height", "20e-3"},
                               {"entry", ""},
                               {"output directory", (folder / "out").string()}});
  EXPECT_EQ(studies::run_deck(file.string()), 2);
  const auto summary = study_test::read(folder / "out" / "summary.json");
  EXPECT_TRUE(has(summary, "\"status\": \"diverged\"")) << summary;
  EXPECT_TRUE(has(summary, "\"stage\": \"preparing the model\"")) << summary;
  EXPECT_TRUE(has(summary, "left the domain")) << summary;
  EXPECT_TRUE(has(summary, "no checkpoint was written")) << summary;
  EXPECT_TRUE(has(summary, "\"peak memory [MiB]\"")) << summary;
  EXPECT_TRUE(has(study_test::read(folder / "out" / "progress.json"), "\"status\": \"diverged\""));
}

TEST(HostileDeck, TrajectoryIdsTakeRangesAndRefuseWhatIsNotAnId)
{
  const auto ids_of = [](const std::string &value) {
    const auto file = study_test::write_temp_file(
        "ids.prm", minimal + "subsection run\n  set trajectory ids = " + value + "\nend\n");
    auto loaded = studies::load_deck(file);
    loaded.deck->enter("run");
    return loaded.deck->get_ids("trajectory ids");
  };
  EXPECT_EQ(ids_of("1-3, 7, 10 - 11"), (std::vector<std::uint64_t>{1, 2, 3, 7, 10, 11}));
  EXPECT_TRUE(ids_of("").empty());
  for (const std::string bad :
       {"5-2", "0", "1.5", "x", "1-20000000", "9007199254740993", "5-", "1,,2", "1-2-3"})
    {
      SCOPED_TRACE(bad);
      try
        {
          ids_of(bad);
          ADD_FAILURE() << "accepted";
        }
      catch (const studies::DeckError &e)
        {
          EXPECT_TRUE(has(e.what(), "section 'run', key 'trajectory ids'")) << e.what();
        }
    }
}
