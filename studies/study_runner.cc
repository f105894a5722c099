#include <dem/io/atomic_file.h>
#include <dem/simulation.h>
#include <studies/common/json.h>
#include <studies/common/plot_script.h>
#include <studies/common/processes.h>
#include <studies/common/progress.h>
#include <studies/study_runner.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>

namespace studies
{
  void declare_top_level(Deck &deck)
  {
    std::string kinds;
    for (const auto &entry : study_registry())
      kinds += (kinds.empty() ? "" : "; ") + entry.name + " (" + entry.dimensions_text() + ": " +
               entry.summary + ")";
    deck.declare("study", "generic", dealii::Patterns::Selection(study_names("|")), "",
                 "Kind of study (see 'demfem list-studies'): " + kinds + ".");
    deck.declare("dimension", "2", dealii::Patterns::Integer(2, 3), "",
                 "2: discs of unit thickness; 3: spheres.");
    deck.declare("materials", "", dealii::Patterns::Anything(), "",
                 "Names of the materials, comma separated; each has a 'subsection material "
                 "<name>'.");
    deck.declare("measurement regions", "", dealii::Patterns::Anything(), "",
                 "Names of measurement circles (2D) or spheres (3D), comma separated; each "
                 "has a 'subsection region <name>' and is recorded in the history.");
    deck.declare("walls", "", dealii::Patterns::Anything(), "",
                 "Names of the walls, comma separated; each has a 'subsection wall <name>'.");
    deck.declare("stages", "", dealii::Patterns::Anything(), "",
                 "Names of the loading stages in the order they run, comma separated; each has "
                 "a 'subsection stage <name>' with its settings and end condition (generic "
                 "study). Without stages the run has one stage, set by 'subsection run'.");

    deck.enter("sweep");
    deck.declare("entry", "", dealii::Patterns::Anything(), "",
                 "A deck entry to run with each of the sweep's values, as 'section/key' (for "
                 "example 'stage compression/servos' or 'material sand/friction'); empty: one "
                 "run. Each run writes its results to its own folder in the output directory, "
                 "and sweep.json there gathers their summaries.");
    deck.declare("values", "", dealii::Patterns::Anything(), "",
                 "The values of the entry, separated by '|' (a value may hold commas and "
                 "semicolons), each checked against the entry's allowed values before any run.");
    deck.declare("plot x", "", dealii::Patterns::Anything(), "",
                 "History column for the x axis of the combined figure plots/sweep.png (its name "
                 "without the unit, e.g. 'time'); empty: no figure.");
    deck.declare("plot y", "", dealii::Patterns::Anything(), "",
                 "History column for the y axis of the combined figure.");
    deck.declare("plot summary", "", dealii::Patterns::Anything(), "",
                 "Numbers of the runs' summaries to draw against the swept value in "
                 "plots/sweep_summary.png, separated by ';', named as in sweep.csv (e.g. 'mean "
                 "of the tests: secant modulus E50 [Pa]'); empty: none.");
    deck.declare("processes", "1", dealii::Patterns::Integer(1, 256), "-",
                 "Runs of the sweep at a time, each its own process sharing the cores (results "
                 "do not depend on it).");
    deck.leave();
  }

  LoadedDeck load_deck(const std::string &file)
  {
    // Pass 1: which study, which dimension, which names.
    Deck first(file);
    declare_top_level(first);
    first.parse(true);
    LoadedDeck  loaded;
    StudySetup &setup     = loaded.setup;
    setup.names.materials = first.get_names("materials");
    setup.names.walls     = first.get_names("walls");
    setup.names.regions   = first.get_names("measurement regions");
    setup.names.stages    = first.get_names("stages");
    setup.dimension       = static_cast<int>(first.get_integer("dimension"));
    setup.study           = first.get("study");
    loaded.entry          = find_study(setup.study);
    if (!loaded.entry) // (the deck's pattern admits the registered names only)
      first.fail("study", "one of " + study_names(", ", "'"));
    if (!loaded.entry->run(setup.dimension))
      first.fail("dimension", loaded.entry->dimensions_text() + " for the " + setup.study +
                                  " study (studies in " + std::to_string(setup.dimension) +
                                  "D: " + study_names(", ", "'", setup.dimension) + ")");
    if (setup.names.materials.empty() && loaded.entry->needs_materials)
      first.fail("materials", "at least one material name");

    // Pass 2: everything, strictly (an unknown key is an error).
    loaded.deck = std::make_unique<Deck>(file);
    declare_top_level(*loaded.deck);
    loaded.entry->declare(*loaded.deck, setup);
    loaded.deck->parse(false);

    // A listed name without its section would silently take the defaults.
    const struct
    {
      const char                     *key, *section;
      const std::vector<std::string> *names;
    } lists[] = {{"materials", "material", &setup.names.materials},
                 {"walls", "wall", &setup.names.walls},
                 {"measurement regions", "region", &setup.names.regions},
                 {"stages", "stage", &setup.names.stages}};
    for (const auto &list : lists)
      for (auto name = list.names->begin(); name != list.names->end(); ++name)
        if (list.names != &setup.names.materials || loaded.entry->needs_materials)
          {
            if (std::find(list.names->begin(), name, *name) != name)
              first.fail(list.key, "distinct names ('" + *name + "' is given twice)");
            if (!loaded.deck->has_section(std::string(list.section) + " " + *name))
              first.fail(list.key, std::string("names that each have a 'subsection ") + list.section +
                                       " <name>' (there is none for '" + *name + "')");
          }
    return loaded;
  }

  namespace
  {
    std::string get_entry(dealii::ParameterHandler &prm, const std::vector<std::string> &sections,
                          const std::string &key);

    int run_study(LoadedDeck &loaded, const std::string &out);

    /// A memory figure of the process [B] from /proc/self/status ("VmHWM":
    /// the peak since the last reset, "VmRSS": now); 0 where not known.
    std::size_t process_memory(const std::string &key)
    {
      std::ifstream in("/proc/self/status");
      for (std::string line; std::getline(in, line);)
        if (line.rfind(key + ":", 0) == 0)
          return std::strtoull(line.c_str() + key.size() + 1, nullptr, 10) * 1024;
      return 0;
    }

    /// Count the peak memory from now: Linux resets VmHWM on writing 5 to
    /// clear_refs (where it cannot, the peak is the process's); the resident
    /// memory now, of the libraries and the deck.
    std::size_t reset_peak_memory()
    {
      std::ofstream("/proc/self/clear_refs") << "5";
      dem::reset_largest_particle_count();
      return process_memory("VmRSS");
    }

    /// Why a run ended with `code`: its summary's "stop reason" where it has
    /// one (a diverged run's diagnostic), else the exit code.
    std::string stop_reason(const std::string &out, const int code)
    {
      const std::string summary = out.empty() ? std::string() : read_text(out + "/summary.json");
      const std::string key     = "\"stop reason\": \"";
      const std::size_t at      = summary.find(key);
      std::string       reason;
      if (at != std::string::npos)
        {
          for (std::size_t k = at + key.size(); k < summary.size() && summary[k] != '"'; ++k)
            {
              if (summary[k] == '\\' && k + 1 < summary.size())
                {
                  const char c = summary[++k];
                  reason += c == 'n' ? '\n' : c == 't' ? '\t' : c;
                }
              else
                reason += summary[k];
            }
        }
      return reason.empty() ? "exit code " + std::to_string(code)
                            : reason + " (exit code " + std::to_string(code) + ")";
    }

    /// The summary the run wrote to `out` since `started`, with its peak
    /// memory added, and for DEM studies the peak above the memory `base` at
    /// the start per particle of its largest model.
    void add_peak_memory(const std::string &out, const std::filesystem::file_time_type started,
                         const std::size_t base)
    {
      if (!first_process()) // the one that writes the summary
        return;
      const std::string file = out + "/summary.json";
      std::error_code   ec;
      if (!std::filesystem::exists(file, ec) || std::filesystem::last_write_time(file, ec) < started || ec)
        return;
      std::string       summary = read_text(file);
      const std::size_t close   = summary.rfind('}');
      const std::size_t last    = summary.find_last_not_of(" \n\t", close == 0 ? 0 : close - 1);
      const std::size_t bytes = process_memory("VmHWM"), particles = dem::largest_particle_count();
      if (close == std::string::npos || last == std::string::npos || bytes == 0)
        return;
      std::ostringstream entries;
      entries << (summary[last] == '{' ? "\n" : ",\n")
              << "  \"peak memory [MiB]\": " << json_number(bytes / 1048576.0);
      if (particles > 0)
        entries << ",\n  \"peak memory above the start per particle [B]\": "
                << json_number(std::round(double(bytes - std::min(base, bytes)) / particles))
                << ",\n  \"particles of the largest model\": " << particles;
      summary.insert(last + 1, entries.str());
      try
        {
          dem::io::write_file_atomically(file, summary);
        }
      catch (const std::exception &e) // the summary as the study wrote it stands
        {
          std::cerr << "demfem: warning: the peak memory could not be added to " << file << ": " << e.what()
                    << "\n";
        }
    }

    /// Run the study of `loaded`, its progress in the output directory's
    /// progress.json, ending with its status.
    int run_loaded(LoadedDeck &loaded)
    {
      std::string out;
      if (!loaded.entry->output_section.empty())
        {
          // Temporaries of a run killed while writing are of no use to this one.
          out = get_entry(loaded.deck->prm(), {loaded.entry->output_section}, "output directory");
          const std::size_t removed = dem::io::remove_stale_temporaries(out);
          if (removed > 0)
            std::cout << "removed " << removed << " temporary file(s) of an interrupted run from " << out
                      << "/\n";
          open_progress_file(out + "/progress.json", loaded.setup.study);
        }
      const std::size_t base    = reset_peak_memory();
      const auto        started = std::filesystem::file_time_type::clock::now();
      try
        {
          const int code = run_study(loaded, out);
          if (!out.empty())
            add_peak_memory(out, started - std::chrono::seconds(1), base); // (file times are coarse)
          if (!out.empty()) // its own file, not that of a study that runs it
            finish_progress_file(code == 0   ? "completed"
                                 : code == 2 ? "diverged"
                                             : "failed",
                                 code == 0 ? "" : stop_reason(out, code));
          return code;
        }
      catch (const std::exception &e)
        {
          if (!out.empty())
            finish_progress_file("failed", e.what());
          throw;
        }
    }

    int run_study(LoadedDeck &loaded, const std::string &out)
    {
      const auto started = std::chrono::steady_clock::now();
      try
        {
          return loaded.entry->run(loaded.setup.dimension)(*loaded.deck, loaded.setup);
        }
      catch (const dem::DivergenceError &e)
        {
          // A study reports divergence in its tests itself; one while it prepares
          // its model still leaves a summary saying so, naming the last checkpoint.
          if (out.empty())
            throw;
          std::string     checkpoint;
          std::error_code ec;
          auto            newest = std::filesystem::file_time_type::min();
          for (auto it = std::filesystem::directory_iterator(out, ec);
               !ec && it != std::filesystem::directory_iterator(); it.increment(ec))
            if (it->path().filename().string().rfind("restart", 0) == 0 && it->last_write_time(ec) > newest)
              {
                newest     = it->last_write_time(ec);
                checkpoint = it->path().string();
              }
          const double seconds =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
          return write_diverged_summary(out, loaded.setup.study, "preparing the model",
                                        std::string(e.what()) + (checkpoint.empty()
                                                                     ? "; no checkpoint was written"
                                                                     : "; last checkpoint " + checkpoint),
                                        seconds);
        }
    }

    /// Call f() inside the subsections `sections` of the parsed deck.
    template <typename F>
    auto in_sections(dealii::ParameterHandler &prm, const std::vector<std::string> &sections, F f)
    {
      for (const auto &s : sections)
        prm.enter_subsection(s);
      auto leave = [&] {
        for (std::size_t k = 0; k < sections.size(); ++k)
          prm.leave_subsection();
      };
      try
        {
          auto result = f();
          leave();
          return result;
        }
      catch (...)
        {
          leave();
          throw;
        }
    }

    /// Set entry `key` of `sections` to `value` in the parsed deck; false if the
    /// value does not match the entry's pattern.
    bool set_entry(dealii::ParameterHandler &prm, const std::vector<std::string> &sections,
                   const std::string &key, const std::string &value)
    {
      return in_sections(prm, sections, [&] {
        try
          {
            prm.set(key, value);
            return true;
          }
        catch (const dealii::ExceptionBase &)
          {
            return false;
          }
      });
    }

    std::string get_entry(dealii::ParameterHandler &prm, const std::vector<std::string> &sections,
                          const std::string &key)
    {
      return in_sections(prm, sections, [&] { return prm.get(key); });
    }

    /// A folder name for case k with value v: "k_v" with anything but letters,
    /// digits, '.', '+' and '-' as '_'.
    std::string case_folder(const std::size_t k, const std::string &value)
    {
      std::string name = std::to_string(k) + "_";
      for (const char c : value)
        name += std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '+' || c == '-' ? c : '_';
      return name.substr(0, 64);
    }

  } // namespace

  int run_deck(const std::string &file)
  {
    auto  loaded = load_deck(file);
    Deck &deck   = *loaded.deck;
    deck.enter("sweep");
    const std::string entry  = deck.get("entry");
    const auto        values = split(deck.get("values"), '|');
    const std::string plot_x = deck.get("plot x"), plot_y = deck.get("plot y");
    const std::string plot_summary = deck.get("plot summary");
    const auto        processes    = static_cast<std::size_t>(deck.get_integer("processes"));
    deck.leave();
    if (entry.empty())
      return run_loaded(loaded);
    auto fail = [&](const std::string &key, const std::string &expected) {
      deck.enter("sweep");
      deck.fail(key, expected);
    };

    // The entry: sections and key, declared, and not one that shapes the deck.
    auto path = split(entry, '/');
    if (path.size() < 2 || path.back().empty())
      fail("entry", "'section/key' of a deck entry in a subsection");
    const std::string key = path.back();
    path.pop_back();
    const std::string out_section = loaded.entry->output_section, out_key = "output directory";
    if (path.front() == "sweep" || (path.size() == 1 && path[0] == out_section && key == out_key))
      fail("entry", "an entry of the model, not of the sweep or the output directory");
    if (!deck.declares(path, key))
      fail("entry", "an entry the deck declares, as 'section/key' (see 'demfem print-parameters')");
    const std::string base = get_entry(deck.prm(), path, key);
    if (values.empty())
      fail("values", "at least one value, separated by '|'");
    for (std::size_t k = 0; k < values.size(); ++k)
      if (!set_entry(deck.prm(), path, key, values[k]))
        fail("values", "values allowed for '" + entry + "' (value " + std::to_string(k + 1) + ", '" +
                           values[k] + "', is not)");
    set_entry(deck.prm(), path, key, base);

    const std::string        out = get_entry(deck.prm(), {out_section}, out_key);
    std::vector<std::string> folders(values.size());
    std::vector<int>         codes(values.size(), 0);
    for (std::size_t k = 0; k < values.size(); ++k)
      folders[k] = case_folder(k + 1, values[k]);
    auto run_case = [&](const std::size_t k) {
      std::cout << "sweep " << k + 1 << "/" << values.size() << ": " << entry << " = " << values[k]
                << std::endl;
      set_entry(deck.prm(), path, key, values[k]);
      set_entry(deck.prm(), {out_section}, out_key, out + "/" + folders[k]);
      try
        {
          return run_loaded(loaded);
        }
      catch (const std::exception &e)
        {
          std::cerr << "demfem: sweep " << k + 1 << " (" << values[k] << "): " << e.what() << "\n";
          return 1;
        }
    };
    // sweep.json and sweep.csv with the runs done so far (rewritten after each:
    // a sweep stopped half way keeps what it has).
    auto write_tables = [&](const std::size_t done) {
      std::ostringstream json, csv;
      json << "{\n  \"entry\": " << json_string(entry) << ",\n  \"cases\": [";
      std::vector<std::string> columns;
      for (std::size_t k = 0; k < done; ++k)
        {
          std::string summary = read_text(out + "/" + folders[k] + "/summary.json");
          while (!summary.empty() && std::isspace(static_cast<unsigned char>(summary.back())))
            summary.pop_back();
          json << (k ? "," : "") << "\n    {\"value\": " << json_string(values[k])
               << ", \"folder\": " << json_string(folders[k]) << ", \"exit code\": " << codes[k]
               << ", \"summary\": " << (summary.empty() ? "null" : summary) << "}";
          // The table: the summary's top-level numbers, one row per value.
          static const std::regex            number(R"re(\n  "([^"]+)": ([-+0-9.eE]+),?(?=\n))re");
          std::map<std::string, std::string> row;
          std::vector<std::string>           order;
          for (auto it = std::sregex_iterator(summary.begin(), summary.end(), number);
               it != std::sregex_iterator(); ++it)
            {
              order.push_back((*it)[1]);
              row[(*it)[1]] = (*it)[2];
            }
          if (columns.empty())
            {
              columns = order;
              csv << "# demfem sweep of " << entry << ": the numbers of each run's summary.json\n"
                  << "value";
              for (const auto &c : columns)
                csv << "," << c;
              csv << "\n";
            }
          std::string value = values[k];
          std::replace(value.begin(), value.end(), ',', ' ');
          csv << value;
          for (const auto &c : columns)
            csv << "," << (row.count(c) ? row[c] : "");
          csv << "\n";
        }
      dem::io::write_file_atomically(out + "/sweep.json", json.str() + "\n  ]\n}\n");
      dem::io::write_file_atomically(out + "/sweep.csv", csv.str());
    };

    // One child process per run, `processes` at a time (the tables are
    // rewritten after each run only when they run in order).
    codes = run_in_processes(values.size(), processes, run_case, [&](const std::size_t k) {
      if (processes <= 1)
        write_tables(k + 1);
    });
    if (processes > 1)
      write_tables(values.size());
    int exit_code = 0;
    for (const int c : codes)
      exit_code = std::max(exit_code, c);
    set_entry(deck.prm(), {out_section}, out_key, out);
    if (!plot_x.empty() && !plot_y.empty())
      run_plot_script("plot_sweep.py", {out, plot_x, plot_y});
    if (!plot_summary.empty())
      run_plot_script("plot_sweep.py", {out, "--summary", plot_summary});
    std::cout << "sweep of " << entry << ": " << values.size() << " runs, summaries in " << out
              << "/sweep.json and sweep.csv\n";
    return exit_code;
  }

  void print_parameter_reference(std::ostream &out, const int dim, const bool prm, const std::string &study)
  {
    const StudyEntry *entry = find_study(study);
    if (!entry || !entry->run(dim))
      throw std::invalid_argument("no " + std::to_string(dim) + "D study '" + study + "' (studies in " +
                                  std::to_string(dim) + "D: " + study_names(", ", "'", dim) + ")");
    Deck deck("(reference)");
    declare_top_level(deck);
    StudySetup setup; // one example name of each kind
    setup.study     = study;
    setup.dimension = dim;
    entry->declare(deck, setup);
    out << "# demfem deck reference, " << study << " study, " << dim
        << "D (generated by 'demfem print-parameters'; do not edit)\n";
    if (prm)
      deck.prm().print_parameters(out, dealii::ParameterHandler::PRM);
    else
      deck.print_reference(out);
  }
} // namespace studies
