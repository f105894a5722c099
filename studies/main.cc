// demfem: one executable for every study.
#include <dem/contact/force_model.h>
#include <dem/core/thread_choice.h>
#include <dem/simulation.h>
#include <studies/calibration/calibration.h>
#include <studies/common/progress.h>
#include <studies/deck/deck.h>
#include <studies/study_runner.h>

#include <deal.II/base/parameter_handler.h>

#include <mpi.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>

namespace
{
  std::string dem_kernel_names()
  {
    std::string s;
    for (const auto &v : dem::kernel_variants_available())
      s += (s.empty() ? "" : ", ") + v;
    return s;
  }

  std::string default_kernels()
  {
    try
      {
        return dem::kernel_variant();
      }
    catch (const std::exception &e)
      {
        return std::string("none: ") + e.what();
      }
  }

  std::string usage()
  {
    std::ostringstream text;
    text << R"(demfem: discrete element studies for geomechanics.

Usage:
  demfem run [--quiet] DECK.prm
                               run the study described by a deck; --quiet:
                               print warnings and errors only (the output
                               directory's progress.json tells how far it is)
  demfem calibrate [--quiet] DECK.prm
                               find the micro-parameters that give the lab
                               results of a calibration deck (docs/calibration.md);
                               under mpiexec each rank runs its share of the
                               lab-test runs
  demfem list-studies          the studies a deck can choose ('set study = ...'),
                               with their dimensions
  demfem print-parameters [--study NAME] [--dim 2|3] [--format reference|prm]
                               print every deck entry of a study (default
                               generic) with its default, allowed values, unit
                               and description (prm: a deck of all defaults to
                               start from)
  demfem --help                this text

Studies: )"
         << studies::study_names(", ") << R"(.
A deck is a deal.II parameter file; see docs/ and the decks in studies/.
Results go to the deck's 'output directory' (history.csv, summary.json,
particles.xdmf with particles_*.h5 for ParaView).

Environment:
  OMP_NUM_THREADS              threads (default: as many as pay, measured while
                               the model runs)
  DEMFEM_KERNELS               the contact-force kernels, one of )"
         << dem_kernel_names() << R"(
                               (default: the fastest this processor runs, here
                               )"
         << default_kernels() << R"(); all give the same results
)";
    return text.str();
  }

  int list_studies(int argc, char **argv)
  {
    if (argc == 3 && std::string(argv[2]) == "--references")
      studies::print_reference_list(std::cout);
    else if (argc == 2)
      studies::print_study_list(std::cout);
    else
      {
        std::cerr << "demfem list-studies: expected no option or --references\n";
        return 1;
      }
    return 0;
  }

  int print_parameters(int argc, char **argv)
  {
    int         dim       = 2;
    bool        dim_given = false;
    bool        prm       = false;
    std::string study     = "generic";
    for (int a = 2; a < argc; ++a)
      {
        const std::string arg = argv[a];
        if (arg == "--dim" && a + 1 < argc)
          {
            const std::string d = argv[++a];
            if (d != "2" && d != "3")
              {
                std::cerr << "demfem print-parameters: --dim must be 2 or 3\n";
                return 1;
              }
            dim       = std::stoi(d);
            dim_given = true;
          }
        else if (arg == "--study" && a + 1 < argc)
          study = argv[++a];
        else if (arg == "--format" && a + 1 < argc)
          {
            const std::string f = argv[++a];
            if (f != "prm" && f != "reference")
              {
                std::cerr << "demfem print-parameters: --format must be reference or prm\n";
                return 1;
              }
            prm = f == "prm";
          }
        else
          {
            std::cerr << "demfem print-parameters: unknown option '" << arg << "'\n" << usage();
            return 1;
          }
      }
    const studies::StudyEntry *entry = studies::find_study(study);
    if (!entry)
      {
        std::cerr << "demfem print-parameters: --study must be one of " << studies::study_names(", ", "\"")
                  << "\n";
        return 1;
      }
    if (!entry->run(dim))
      {
        if (dim_given)
          {
            std::cerr << "demfem print-parameters: the " << study << " study is " << entry->dimensions_text()
                      << " only\n";
            return 1;
          }
        dim = entry->dimensions().front();
      }
    studies::print_parameter_reference(std::cout, dim, prm, study);
    return 0;
  }
} // namespace

namespace
{
  /// The arguments of `demfem run|calibrate [--quiet] DECK`: the deck, and
  /// quiet mode set; false (after a message) where they are not that.
  bool deck_and_quiet(int argc, char **argv, std::string &deck)
  {
    bool quiet = false;
    for (int a = 2; a < argc; ++a)
      if (!std::strcmp(argv[a], "--quiet") || !std::strcmp(argv[a], "-q"))
        quiet = true;
      else if (deck.empty() && argv[a][0] != '-')
        deck = argv[a];
      else
        {
          std::cerr << "demfem " << argv[1] << ": unexpected '" << argv[a]
                    << "' (expected one deck file and optionally --quiet)\n"
                    << usage();
          return false;
        }
    if (deck.empty())
      {
        std::cerr << "demfem " << argv[1] << ": expected one deck file\n" << usage();
        return false;
      }
    studies::set_quiet(quiet);
    return true;
  }

  /// `demfem calibrate [--quiet] DECK`: 0 every target met, 4 the best
  /// compromise, 1 a bad deck. Started by mpiexec, the ranks share the runs.
  int calibrate(int argc, char **argv)
  {
    std::string deck;
    if (!deck_and_quiet(argc, argv, deck))
      return 1;
    const bool under_mpiexec = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE");
    if (under_mpiexec)
      MPI_Init(&argc, &argv);
    struct Finalise
    {
      bool on;
      ~Finalise()
      {
        if (on)
          MPI_Finalize();
      }
    } finalise{under_mpiexec};
    return studies::calibration::run_calibration(deck, "/proc/self/exe");
  }

  /// OpenMP threads that spin long at a barrier collapse when another job
  /// shares the cores (libgomp's default: 0.55 against 9 million
  /// particle-steps/s on two cores, bench/README.md); a short spin keeps the
  /// idle speed and most of the loaded one. libgomp reads its settings when it
  /// loads, so the process starts again with them where the user set none.
  void choose_thread_waiting(char **argv)
  {
    if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT"))
      return;
    ::setenv("GOMP_SPINCOUNT", "2000", 1);
    ::execv("/proc/self/exe", argv); // returns only if it failed: go on as we are
  }
} // namespace

int main(int argc, char **argv)
{
  choose_thread_waiting(argv);
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help"))
    {
      std::cout << usage();
      return argc < 2 ? 1 : 0;
    }
  const std::string command = argv[1];
  try
    {
      if (command == "run")
        {
          std::string deck;
          if (!deck_and_quiet(argc, argv, deck))
            return 1;
          dem::kernel_variant(); // (a DEMFEM_KERNELS the processor cannot run: an error now)
          // As many threads as pay, unless the user said how many.
          dem::choose_threads_by_measuring(std::getenv("OMP_NUM_THREADS") == nullptr);
          return studies::run_deck(deck);
        }
      if (command == "calibrate")
        return calibrate(argc, argv);
      if (command == "print-parameters")
        return print_parameters(argc, argv);
      if (command == "list-studies")
        return list_studies(argc, argv);
      std::cerr << "demfem: unknown command '" << command << "'\n" << usage();
      return 1;
    }
  catch (const studies::DeckError &e)
    {
      std::cerr << "demfem: " << e.what() << "\n";
      return 1;
    }
  catch (const std::exception &e)
    {
      std::cerr << "demfem: error: " << e.what() << "\n";
      return 3;
    }
}
