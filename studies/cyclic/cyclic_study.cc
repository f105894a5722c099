#include <dem/io/atomic_file.h>
#include <studies/common/csv_table.h>
#include <studies/common/json.h>
#include <studies/common/plot_script.h>
#include <studies/common/processes.h>
#include <studies/common/progress.h>
#include <studies/compression/compression_study.h>
#include <studies/cyclic/cyclic_results.h>
#include <studies/cyclic/cyclic_study.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

namespace studies
{
  namespace
  {
    using dealii::Patterns::Anything;
    using dealii::Patterns::Double;
    using dealii::Patterns::Integer;
    const std::string section = "cyclic loading";
    constexpr double  nan     = std::numeric_limits<double>::quiet_NaN();

    /// The folder of a case: "amplitude_0.001", "csr_0.15".
    std::string case_folder(const std::string &prefix, const double x)
    {
      std::ostringstream s;
      s << prefix << std::setprecision(6) << x;
      return s.str();
    }

    /// A number with all the digits of a double (a deck entry that gives it back).
    std::string all_digits(const double x)
    {
      std::ostringstream s;
      s << std::setprecision(17) << x;
      return s.str();
    }

    /// Set `key` of the deck's section `path` to `value` (the pattern checks it).
    void set_entry(Deck &deck, const std::string &path, const std::string &key, const std::string &value)
    {
      deck.prm().enter_subsection(path);
      deck.prm().set(key, value);
      deck.prm().leave_subsection();
    }

    /// What one amplitude's run gave.
    struct Amplitude
    {
      double      amplitude = 0, measured = nan; ///< asked, half the last loop's strain range
      int         cycles = 0, code = 0;
      double      secant = nan, damping = nan, first_loading = nan, ratio = nan;
      double      first_secant = nan, first_damping = nan;
      double      volumetric = nan, axial = nan; ///< accumulated at the end
      std::string status = "not run";
    };

    /// What one stress ratio's run gave (cyclic resistance).
    struct Resistance
    {
      double      ratio = 0, cycles_to_liquefaction = nan, volume_change = 0;
      double      mean_after_first = nan, mean_at_end = nan; ///< p' / p0
      int         cycles = 0, code = 0;
      bool        liquefied = false;
      std::string criterion = "none", status = "not run";
    };

    /// The case runs of the study: run k sets its entries (`set_case`) and runs
    /// the compression study into out/folders[k], `processes` at a time; a deck
    /// error that every run met is thrown once, as the deck's.
    template <int dim>
    std::vector<int> run_cases(Deck &deck, const StudySetup &setup, const std::string &out,
                               const std::vector<std::string> &folders, const std::size_t processes,
                               const std::function<void(std::size_t)> &set_case, const std::string &what)
    {
      const std::string lab      = compression_section(dim);
      auto              run_case = [&](const std::size_t k) {
        set_case(k);
        set_entry(deck, lab, "output directory", out + "/" + folders[k]);
        std::filesystem::create_directories(out + "/" + folders[k]);
        std::filesystem::remove(out + "/" + folders[k] + "/error.txt"); // of an earlier run
        open_progress_file(out + "/" + folders[k] + "/progress.json", setup.study);
        std::cout << "cyclic loading: " << folders[k] << " (" << k + 1 << "/" << folders.size() << ")"
                  << std::endl;
        try
          {
            const int code = run_compression_study<dim>(deck, setup);
            finish_progress_file(code == 0 ? "completed" : code == 2 ? "diverged" : "failed", "");
            return code;
          }
        catch (const std::exception &e)
          {
            // Its folder keeps the reason (a child process has only its exit code).
            finish_progress_file("failed", e.what());
            dem::io::write_file_atomically(out + "/" + folders[k] + "/error.txt",
                                                        std::string(e.what()) + "\n");
            if (processes <= 1)
              throw;
            std::cerr << "demfem: " << folders[k] << ": " << e.what() << "\n";
            return 1;
          }
      };
      std::size_t ended = 0;
      StageClock  clock;
      const auto  codes      = run_in_processes(folders.size(), processes, run_case, [&](const std::size_t) {
        ++ended;
        ProgressReport r;
        r.stage = std::to_string(ended) + " of " + std::to_string(folders.size()) + " " + what + " done";
        r.share = static_cast<double>(ended) / static_cast<double>(folders.size());
        const std::string text = clock.report(r);
        std::cout << "cyclic loading: " << r.stage << " | " << text << std::endl;
      });
      bool        all_failed = !codes.empty();
      for (const int c : codes)
        all_failed = all_failed && c == 1;
      if (all_failed && std::filesystem::exists(out + "/" + folders[0] + "/error.txt"))
        {
          std::ifstream in(out + "/" + folders[0] + "/error.txt");
          std::string   message;
          std::getline(in, message);
          throw DeckError(message);
        }
      return codes;
    }

    /**
     * The results of the cases from their runs: each with its exit code and
     * status, then `read(k, r, dir)` reads case k's tables from `dir`, the
     * folder of its test. A table that cannot be read is a warning and the
     * case's status.
     */
    template <typename Result, typename Read>
    std::vector<Result> read_cases(const std::vector<int> &codes, const std::vector<std::string> &folders,
                                   const std::string &out, const std::string &test, Read read)
    {
      std::vector<Result> results(codes.size());
      for (std::size_t k = 0; k < codes.size(); ++k)
        {
          auto &r  = results[k];
          r.code   = codes[k];
          r.status = codes[k] == 0 ? "completed" : codes[k] == 2 ? "diverged" : "failed";
          try
            {
              read(k, r, out + "/" + folders[k] + "/" + test);
            }
          catch (const std::exception &e)
            {
              if (r.status == "completed")
                r.status = std::string("no results: ") + e.what();
              std::cerr << "demfem: warning: " << folders[k] << ": " << e.what() << "\n";
            }
        }
      return results;
    }

    /// Increasing, each once: or a deck error naming `key`.
    void check_increasing(const Deck &deck, const std::vector<double> &v, const std::string &key)
    {
      for (std::size_t k = 1; k < v.size(); ++k)
        if (!(v[k] > v[k - 1]))
          deck.fail(key, "values in increasing order, each once");
    }
  } // namespace

  void declare_cyclic_study(Deck &deck, const StudySetup &setup)
  {
    declare_compression_study(deck, setup);
    deck.enter(section);
    deck.declare("strain amplitudes", "1e-5, 1e-4, 1e-3, 1e-2", dealii::Patterns::List(Double(1e-9, 0.5), 1),
                 "-",
                 "Axial strain amplitudes, increasing: one run each of the compression section's "
                 "specimen (the same seed, so the same specimen), consolidated at its confining "
                 "pressure and then cycled 'cycles' times between -amplitude and +amplitude about "
                 "the consolidated state (the section's 'loading' is set to 'cyclic strain' and its "
                 "'strain amplitude' to each of these).");
    deck.declare("test", "modulus reduction",
                 dealii::Patterns::Selection("modulus reduction|cyclic resistance"), "",
                 "modulus reduction: strain-controlled cycles at each of the 'strain amplitudes' with the "
                 "side walls at the confining pressure (drained): the modulus-reduction and damping "
                 "curves. cyclic resistance: two-way stress-controlled cycles at constant volume "
                 "(undrained) at each of the 'cyclic stress ratios', each until liquefaction (the "
                 "section's 'liquefaction mean stress ratio' or 'liquefaction strain') or 'cycles': "
                 "the cycles to liquefaction against the stress ratio.");
    deck.declare("cyclic stress ratios", "0.1, 0.15, 0.2, 0.3", dealii::Patterns::List(Double(1e-6, 10), 1),
                 "-",
                 "Cyclic stress ratios CSR = q_cyc / (2 p0) of the cyclic-resistance test, increasing: the "
                 "deviator cycles between -2 CSR p0 and +2 CSR p0 (p0 the confining pressure; the "
                 "section's 'minimum deviator' and 'maximum deviator' are set to these).");
    deck.declare("processes", "2", Integer(1, 256), "-",
                 "Runs at a time, each in its own process with its share of the cores (1: one "
                 "after the other in this process). The results do not depend on it.");
    deck.declare("output directory", "cyclic_output", Anything(), "",
                 "Where results go: summary.json, modulus_reduction.csv (or cyclic_resistance.csv), "
                 "the figures, and one folder per amplitude (or stress ratio) with the compression "
                 "study's results of its run.");
    deck.declare("plots", "true", dealii::Patterns::Bool(), "",
                 "Draw the figures with scripts/plot_cyclic.py (python3-matplotlib).");
    deck.leave();
  }

  namespace
  {
    /// The modulus-reduction test: strain-controlled drained cycles at each amplitude.
    template <int dim>
    int modulus_reduction(Deck &deck, const StudySetup &setup, const std::string &out,
                          const std::size_t processes, const std::vector<double> &amplitudes,
                          const double confining, const long n_cycles)
    {
      const auto        started = std::chrono::steady_clock::now();
      const std::string lab     = compression_section(dim);
      const std::string test    = compression_case_name(confining);
      std::cout << "demfem cyclic loading, " << dim << "D, modulus reduction: " << amplitudes.size()
                << " strain amplitudes at a confining pressure of " << confining / 1e3 << " kPa, " << n_cycles
                << " cycles each, " << std::min(processes, amplitudes.size()) << " at a time\n";
      std::vector<std::string> folders;
      for (const double a : amplitudes)
        folders.push_back(case_folder("amplitude_", a));
      const auto codes = run_cases<dim>(
          deck, setup, out, folders, processes,
          [&](const std::size_t k) {
            set_entry(deck, lab, "loading", "cyclic strain");
            set_entry(deck, lab, "strain amplitude", all_digits(amplitudes[k]));
          },
          "amplitudes");

      // ---- each run's loops: the last cycle's secant modulus and damping.
      auto results = read_cases<Amplitude>(
          codes, folders, out, test, [&](const std::size_t k, Amplitude &r, const std::string &dir) {
            r.amplitude       = amplitudes[k];
            const auto cycles = read_csv_table(dir + "/cycles.csv");
            const auto secant = cycles.values("secant modulus [Pa]");
            const auto damp   = cycles.values("damping ratio [-]");
            const auto range  = cycles.values("axial strain range [-]");
            const auto ev     = cycles.values("accumulated volumetric strain [-]");
            const auto ea     = cycles.values("accumulated axial strain [-]");
            r.cycles          = static_cast<int>(secant.size());
            if (!secant.empty())
              {
                r.secant        = secant.back();
                r.damping       = damp.back();
                r.measured      = 0.5 * range.back();
                r.volumetric    = ev.back();
                r.axial         = ea.back();
                r.first_secant  = secant.front();
                r.first_damping = damp.front();
              }
            const auto       history = read_csv_table(dir + "/history.csv");
            const auto       cycle_d = history.values("cycle [-]");
            std::vector<int> cycle(cycle_d.begin(), cycle_d.end());
            r.first_loading = cyclic::first_loading_modulus(cycle, history.values("axial strain [-]"),
                                                            history.values("deviator stress [Pa]"));
            if (r.cycles < n_cycles && r.status == "completed")
              r.status = "completed with " + std::to_string(r.cycles) + " loops of " +
                         std::to_string(n_cycles);
          });
      // E_max: the first loading of the smallest amplitude (the specimen's
      // tangent at the start, before any contact slides).
      const double        e_max = results.empty() ? nan : results[0].first_loading;
      std::vector<double> strain, ratio, damping;
      for (auto &r : results)
        {
          r.ratio = r.secant / e_max;
          strain.push_back(r.measured);
          ratio.push_back(r.ratio);
          damping.push_back(r.damping);
        }
      const auto fit           = cyclic::fit_hardin_drnevich(strain, ratio, damping);
      bool       modulus_falls = results.size() > 1, damping_rises = results.size() > 1;
      for (std::size_t k = 1; k < results.size(); ++k)
        {
          modulus_falls = modulus_falls && results[k].secant < results[k - 1].secant;
          damping_rises = damping_rises && results[k].damping > results[k - 1].damping;
        }

      std::ostringstream csv;
      csv << "# demfem cyclic loading, " << dim << "D, confining pressure " << json_number(confining)
          << " Pa: one row per strain amplitude, the secant modulus and damping ratio of the last cycle; "
             "E_max from the first loading of the smallest amplitude; the Hardin-Drnevich fits beside\n"
          << "strain amplitude [-],measured strain amplitude [-],cycles [-],secant modulus [Pa],"
             "modulus ratio E/E_max [-],damping ratio [-],Hardin-Drnevich E/E_max [-],Hardin-Drnevich "
             "damping ratio [-],first loading modulus [Pa],secant modulus of the first cycle [Pa],damping "
             "ratio of the first cycle [-],accumulated axial strain [-],accumulated volumetric strain [-]\n";
      csv << std::setprecision(10);
      for (const auto &r : results)
        csv << r.amplitude << "," << r.measured << "," << r.cycles << "," << r.secant << "," << r.ratio << ","
            << r.damping << "," << fit.modulus_ratio(r.measured) << ","
            << fit.damping(fit.modulus_ratio(r.measured)) << "," << r.first_loading << "," << r.first_secant
            << "," << r.first_damping << "," << r.axial << "," << r.volumetric << "\n";
      dem::io::write_file_atomically(out + "/modulus_reduction.csv", csv.str());

      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      std::ostringstream json;
      json << "{\n  \"study\": \"cyclic\",\n  \"test\": \"modulus reduction\",\n  \"dimension\": " << dim
           << ",\n"
           << "  \"confining pressure [Pa]\": " << json_number(confining) << ",\n"
           << "  \"cycles per amplitude\": " << n_cycles << ",\n"
           << "  \"small-strain modulus E_max [Pa]\": " << json_number(e_max) << ",\n"
           << "  \"small-strain modulus from\": \"the least-squares slope of the first quarter cycle of the "
              "smallest amplitude\",\n"
           << "  \"secant modulus at the smallest amplitude / E_max\": "
           << json_number(results.empty() ? nan : results[0].ratio) << ",\n"
           << "  \"Hardin-Drnevich reference strain\": " << json_number(fit.reference_strain) << ",\n"
           << "  \"Hardin-Drnevich modulus ratio rms misfit\": " << json_number(fit.modulus_rms) << ",\n"
           << "  \"Hardin-Drnevich minimum damping ratio\": " << json_number(fit.damping_minimum) << ",\n"
           << "  \"Hardin-Drnevich maximum damping ratio\": " << json_number(fit.damping_maximum) << ",\n"
           << "  \"Hardin-Drnevich damping rms misfit\": " << json_number(fit.damping_rms) << ",\n"
           << "  \"modulus falls with the amplitude\": " << (modulus_falls ? "true" : "false") << ",\n"
           << "  \"damping rises with the amplitude\": " << (damping_rises ? "true" : "false") << ",\n"
           << "  \"processes\": " << processes << ",\n"
           << "  \"wall clock [s]\": " << json_number(seconds) << ",\n"
           << "  \"modulus reduction\": \"modulus_reduction.csv\",\n"
           << "  \"amplitudes\": [\n";
      for (std::size_t k = 0; k < results.size(); ++k)
        {
          const auto &r = results[k];
          json << "    {\"strain amplitude\": " << json_number(r.amplitude)
               << ", \"measured strain amplitude\": " << json_number(r.measured)
               << ", \"cycles\": " << r.cycles
               << ", \"secant modulus of the last cycle [Pa]\": " << json_number(r.secant)
               << ", \"modulus ratio E/E_max\": " << json_number(r.ratio)
               << ", \"damping ratio of the last cycle\": " << json_number(r.damping)
               << ", \"secant modulus of the first cycle [Pa]\": " << json_number(r.first_secant)
               << ", \"damping ratio of the first cycle\": " << json_number(r.first_damping)
               << ", \"first loading modulus [Pa]\": " << json_number(r.first_loading)
               << ", \"accumulated axial strain\": " << json_number(r.axial)
               << ", \"accumulated volumetric strain\": " << json_number(r.volumetric)
               << ", \"folder\": " << json_string(folders[k] + "/" + test) << ", \"exit code\": " << r.code
               << ", \"status\": " << json_string(r.status) << "}" << (k + 1 < results.size() ? "," : "")
               << "\n";
        }
      json << "  ]\n}\n";
      dem::io::write_file_atomically(out + "/summary.json", json.str());
      std::cout << "cyclic loading: E_max " << e_max / 1e6 << " MPa, reference strain "
                << fit.reference_strain << ", damping " << fit.damping_minimum << " to "
                << fit.damping_maximum << "; " << seconds << " s wall clock\nresults in " << out << "/\n";
      int exit_code = 0;
      for (const int c : codes)
        exit_code = std::max(exit_code, c);
      return exit_code;
    }

    /// The cyclic-resistance test: two-way stress-controlled cycles at constant
    /// volume at each stress ratio, to liquefaction.
    template <int dim>
    int cyclic_resistance(Deck &deck, const StudySetup &setup, const std::string &out,
                          const std::size_t processes, const std::vector<double> &ratios,
                          const double confining, const long n_cycles, const double period,
                          const double mean_ratio, const double strain_limit)
    {
      const auto        started = std::chrono::steady_clock::now();
      const std::string lab     = compression_section(dim);
      const std::string test    = compression_case_name(confining);
      std::cout << "demfem cyclic loading, " << dim << "D, cyclic resistance: " << ratios.size()
                << " cyclic stress ratios at constant volume from a confining pressure of " << confining / 1e3
                << " kPa, at most " << n_cycles << " cycles each, " << std::min(processes, ratios.size())
                << " at a time\n";
      std::vector<std::string> folders;
      for (const double x : ratios)
        folders.push_back(case_folder("csr_", x));
      const auto codes = run_cases<dim>(
          deck, setup, out, folders, processes,
          [&](const std::size_t k) {
            set_entry(deck, lab, "loading", "cyclic stress");
            set_entry(deck, lab, "cyclic confinement", "constant volume");
            set_entry(deck, lab, "minimum deviator", all_digits(-2 * ratios[k] * confining));
            set_entry(deck, lab, "maximum deviator", all_digits(2 * ratios[k] * confining));
          },
          "stress ratios");

      auto results = read_cases<Resistance>(
          codes, folders, out, test, [&](const std::size_t k, Resistance &r, const std::string &dir) {
            r.ratio           = ratios[k];
            const auto cycles = read_csv_table(dir + "/cycles.csv");
            const auto mean   = cycles.values("mean stress at the end [Pa]");
            r.cycles          = static_cast<int>(mean.size());
            if (!mean.empty())
              {
                r.mean_after_first = mean.front() / confining;
                r.mean_at_end      = mean.back() / confining;
              }
            // Liquefaction as the run found it (it stopped there).
            bool         found   = false;
            const auto   summary = read_text(dir + "/../summary.json");
            const double n       = json_number_after(summary, "\"cycles to liquefaction\": ", found);
            if (!found)
              throw std::runtime_error(dir + "/../summary.json has no cycles to liquefaction");
            r.liquefied = std::isfinite(n);
            if (r.liquefied)
              {
                r.cycles_to_liquefaction = n;
                r.criterion              = json_string_after(summary, "\"liquefaction criterion\": ");
              }
            const auto history = read_csv_table(dir + "/history.csv");
            const auto p       = history.values("mean stress [Pa]");
            for (const double x : history.values("volumetric strain [-]"))
              r.volume_change = std::max(r.volume_change, std::abs(x));
            if (!p.empty())
              r.mean_at_end = p.back() / confining;
          });
      // The cyclic-resistance curve CSR = a N^-b through the liquefied runs
      // (least squares of log CSR against log N), and its CSR at 15 cycles.
      std::vector<double> log_n, log_csr;
      for (const auto &r : results)
        if (r.liquefied && r.cycles_to_liquefaction > 0)
          {
            log_n.push_back(std::log(r.cycles_to_liquefaction));
            log_csr.push_back(std::log(r.ratio));
          }
      double slope = nan, intercept = nan;
      if (log_n.size() >= 2)
        {
          double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
          for (std::size_t k = 0; k < log_n.size(); ++k)
            {
              n += 1;
              sx += log_n[k];
              sy += log_csr[k];
              sxx += log_n[k] * log_n[k];
              sxy += log_n[k] * log_csr[k];
            }
          const double det = n * sxx - sx * sx;
          if (det > 0)
            {
              slope     = (n * sxy - sx * sy) / det;
              intercept = (sy - slope * sx) / n;
            }
        }
      // Cycles to liquefaction (none: infinitely many) fall with the stress
      // ratio: each run that liquefied within fewer cycles than the one below it.
      bool fewer_cycles = false;
      for (const auto &r : results)
        fewer_cycles = fewer_cycles || r.liquefied;
      for (std::size_t k = 1; k < results.size(); ++k)
        if (results[k].liquefied || results[k - 1].liquefied)
          fewer_cycles = fewer_cycles && results[k].liquefied &&
                         (!results[k - 1].liquefied ||
                          results[k].cycles_to_liquefaction < results[k - 1].cycles_to_liquefaction);
      double largest_volume_change = 0;
      for (const auto &r : results)
        largest_volume_change = std::max(largest_volume_change, r.volume_change);

      std::ostringstream csv;
      csv << "# demfem cyclic loading, " << dim << "D, cyclic resistance at constant volume from a confining "
          << "pressure p0 = " << json_number(confining)
          << " Pa: one row per cyclic stress ratio; cycles to liquefaction (NaN: none within the cycles)\n"
          << "cyclic stress ratio [-],cycles to liquefaction [-],criterion,cycles [-],mean stress after the "
             "first cycle / p0 [-],mean stress at the end / p0 [-],largest volumetric strain [-]\n"
          << std::setprecision(10);
      for (const auto &r : results)
        csv << r.ratio << "," << r.cycles_to_liquefaction << "," << r.criterion << "," << r.cycles << ","
            << r.mean_after_first << "," << r.mean_at_end << "," << r.volume_change << "\n";
      dem::io::write_file_atomically(out + "/cyclic_resistance.csv", csv.str());

      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      std::ostringstream json;
      json << "{\n  \"study\": \"cyclic\",\n  \"test\": \"cyclic resistance\",\n  \"dimension\": " << dim
           << ",\n"
           << "  \"confining pressure [Pa]\": " << json_number(confining) << ",\n"
           << "  \"largest cycles\": " << n_cycles << ",\n"
           << "  \"cycle period [s]\": " << json_number(period) << ",\n"
           << "  \"liquefaction mean stress ratio\": " << json_number(mean_ratio) << ",\n"
           << "  \"liquefaction strain\": " << json_number(strain_limit) << ",\n"
           << "  \"resistance curve exponent b (CSR = a N^-b)\": " << json_number(-slope) << ",\n"
           << "  \"resistance curve factor a\": " << json_number(std::exp(intercept)) << ",\n"
           << "  \"cyclic stress ratio at 15 cycles\": "
           << json_number(std::exp(intercept + slope * std::log(15.0))) << ",\n"
           << "  \"fewer cycles at a larger stress ratio\": " << (fewer_cycles ? "true" : "false") << ",\n"
           << "  \"largest volumetric strain\": " << json_number(largest_volume_change) << ",\n"
           << "  \"processes\": " << processes << ",\n"
           << "  \"wall clock [s]\": " << json_number(seconds) << ",\n"
           << "  \"cyclic resistance\": \"cyclic_resistance.csv\",\n"
           << "  \"stress ratios\": [\n";
      for (std::size_t k = 0; k < results.size(); ++k)
        {
          const auto &r = results[k];
          json << "    {\"cyclic stress ratio\": " << json_number(r.ratio)
               << ", \"liquefied\": " << (r.liquefied ? "true" : "false")
               << ", \"cycles to liquefaction\": " << json_number(r.cycles_to_liquefaction)
               << ", \"criterion\": " << json_string(r.criterion) << ", \"cycles\": " << r.cycles
               << ", \"mean stress after the first cycle / p0\": " << json_number(r.mean_after_first)
               << ", \"mean stress at the end / p0\": " << json_number(r.mean_at_end)
               << ", \"largest volumetric strain\": " << json_number(r.volume_change)
               << ", \"folder\": " << json_string(folders[k] + "/" + test) << ", \"exit code\": " << r.code
               << ", \"status\": " << json_string(r.status) << "}" << (k + 1 < results.size() ? "," : "")
               << "\n";
        }
      json << "  ]\n}\n";
      dem::io::write_file_atomically(out + "/summary.json", json.str());
      std::cout << "cyclic loading: cyclic resistance";
      for (const auto &r : results)
        std::cout << ", CSR " << r.ratio << ": "
                  << (r.liquefied ? json_number(r.cycles_to_liquefaction) : "no") << " cycles";
      std::cout << "; " << seconds << " s wall clock\nresults in " << out << "/\n";
      int exit_code = 0;
      for (const int c : codes)
        exit_code = std::max(exit_code, c);
      return exit_code;
    }
  } // namespace

  template <int dim>
  int run_cyclic_study(Deck &deck, const StudySetup &setup)
  {
    deck.enter(section);
    const auto        amplitudes = deck.get_numbers("strain amplitudes");
    const auto        ratios     = deck.get_numbers("cyclic stress ratios");
    const std::string test       = deck.get("test");
    const auto        processes  = static_cast<std::size_t>(deck.get_integer("processes"));
    const auto        out        = deck.get("output directory");
    const bool        plots      = deck.get_bool("plots");
    if (test == "modulus reduction")
      check_increasing(deck, amplitudes, "strain amplitudes");
    else
      check_increasing(deck, ratios, "cyclic stress ratios");
    deck.leave();
    deck.enter(compression_section(dim));
    const auto pressures = deck.get_numbers("confining pressures");
    if (pressures.size() != 1)
      deck.fail("confining pressures", "one confining pressure (the strain amplitudes or stress ratios of "
                                       "section '" +
                                           section + "' are this study's tests)");
    if (test == "modulus reduction" && deck.get("loading") == "cyclic stress")
      deck.fail("loading", "'cyclic strain' (or left out): the modulus-reduction test cycles the strain at "
                           "each of the strain amplitudes; for stress control, 'test = cyclic resistance'");
    const double confining    = pressures[0];
    const auto   n_cycles     = deck.get_integer("cycles");
    const double period       = deck.get_double("cycle period");
    const double mean_ratio   = deck.get_double("liquefaction mean stress ratio");
    const double strain_limit = deck.get_double("liquefaction strain");
    deck.leave();
    std::filesystem::create_directories(out);
    const int code = test == "modulus reduction"
                         ? modulus_reduction<dim>(deck, setup, out, processes, amplitudes, confining,
                                                  n_cycles)
                         : cyclic_resistance<dim>(deck, setup, out, processes, ratios, confining, n_cycles,
                                                  period, mean_ratio, strain_limit);
    if (plots)
      run_plot_script("plot_cyclic.py", {out});
    return code;
  }

  template int run_cyclic_study<2>(Deck &, const StudySetup &);
  template int run_cyclic_study<3>(Deck &, const StudySetup &);
} // namespace studies
