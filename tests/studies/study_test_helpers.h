// Reading what a study wrote: files, history rows, summary numbers.
#pragma once

#include <studies/deck/deck.h>
#include <studies/study_runner.h>

#include <gtest/gtest.h>
#include <omp.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace study_test
{
  namespace fs = std::filesystem;

  /// An empty directory demfem_NAME in the temporary directory.
  inline fs::path fresh_dir(const std::string &name)
  {
    const fs::path dir = fs::temp_directory_path() / ("demfem_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
  }

  /// The file `name` holding `text`, in a folder of this process in the
  /// temporary directory (two test runs at once do not share it).
  inline std::string write_temp_file(const std::string &name, const std::string &text)
  {
    const fs::path dir = fs::temp_directory_path() / ("demfem_test_files_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }

  inline std::string read(const fs::path &p)
  {
    std::ifstream      in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  /// Every data row of a history file, by column name.
  inline std::vector<std::map<std::string, double>> all_rows(const fs::path &history)
  {
    std::ifstream                              in(history);
    std::string                                line;
    std::vector<std::string>                   header;
    std::vector<std::map<std::string, double>> rows;
    while (std::getline(in, line))
      {
        if (line.empty() || line[0] == '#')
          continue;
        std::istringstream s(line);
        std::string        item;
        if (header.empty())
          {
            while (std::getline(s, item, ','))
              header.push_back(item);
            continue;
          }
        std::map<std::string, double> row;
        for (std::size_t c = 0; std::getline(s, item, ',') && c < header.size(); ++c)
          row[header[c]] = std::stod(item);
        rows.push_back(row);
      }
    return rows;
  }

  /// The last data row of a history file, by column name.
  inline std::map<std::string, double> last_row(const fs::path &history)
  {
    const auto rows = all_rows(history);
    return rows.empty() ? std::map<std::string, double>{} : rows.back();
  }

  /// Every numeric value of `key` in a summary.json, in order.
  inline std::vector<double> values(const std::string &json, const std::string &key)
  {
    std::vector<double> out;
    const std::regex    re("\"" + std::regex_replace(key, std::regex(R"([\[\]^$.|?*+(){}\\])"), R"(\$&)") +
                           "\": ([-+0-9.eE]+)");
    for (auto it = std::sregex_iterator(json.begin(), json.end(), re); it != std::sregex_iterator(); ++it)
      out.push_back(std::stod((*it)[1]));
    return out;
  }

  /// The one numeric value of `key` in a summary.json (NaN, and a test
  /// failure, unless there is exactly one).
  inline double single_value(const std::string &json, const std::string &key)
  {
    const auto v = values(json, key);
    EXPECT_EQ(v.size(), 1u) << key;
    return v.empty() ? NAN : v[0];
  }

  /// A deck file with the entries `set KEY = ...` given in `replace` set to
  /// their new values (the key must be in the deck), written to `file`. A
  /// key "SECTION/KEY" sets the first entry KEY after `subsection SECTION`
  /// only (after the plain keys); a plain key sets every entry of that name.
  inline void write_deck_with(const fs::path &source, const fs::path &file,
                              const std::map<std::string, std::string> &replace)
  {
    std::string deck = read(source);
    // The plain keys first, then the sections' (which they must not undo).
    std::vector<std::pair<std::string, std::string>> order;
    for (const bool sectioned : {false, true})
      for (const auto &[entry, value] : replace)
        if ((entry.find('/') != std::string::npos) == sectioned)
          order.emplace_back(entry, value);
    for (const auto &[entry, value] : order)
      {
        const auto        slash = entry.find('/');
        const std::string key   = slash == std::string::npos ? entry : entry.substr(slash + 1);
        const std::regex  re("set " + key + " *= *[^\n]*");
        std::size_t       from = 0;
        if (slash != std::string::npos)
          {
            from = deck.find("subsection " + entry.substr(0, slash));
            if (from == std::string::npos)
              throw std::runtime_error("no section '" + entry.substr(0, slash) + "' in " + source.string());
          }
        std::string tail = deck.substr(from);
        if (!std::regex_search(tail, re))
          throw std::runtime_error("no entry '" + entry + "' in " + source.string());
        tail = std::regex_replace(tail, re, "set " + key + " = " + value,
                                  slash == std::string::npos ? std::regex_constants::format_default
                                                             : std::regex_constants::format_first_only);
        deck = deck.substr(0, from) + tail;
      }
    std::ofstream(file) << deck;
  }
  /// Run `executable run deck` in a process of its own (a fork of a
  /// multi-threaded test could inherit a held lock) and kill it as soon as
  /// the file `state` names a checkpoint. Empty when that happened; else what
  /// went wrong.
  inline std::string run_until_first_checkpoint(const std::string &executable, const fs::path &deck,
                                                const fs::path &state)
  {
    std::vector<std::string> arguments = {executable, "run", deck.string()};
    std::vector<char *>      argv;
    for (auto &a : arguments)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t quiet;
    posix_spawn_file_actions_init(&quiet);
    posix_spawn_file_actions_addopen(&quiet, 1, "/dev/null", O_WRONLY, 0);
    pid_t     child   = 0;
    const int spawned = posix_spawn(&child, executable.c_str(), &quiet, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&quiet);
    if (spawned != 0)
      return "the executable " + executable + " could not be started";
    bool killed = false;
    for (int k = 0; k < 6000 && !killed; ++k) // a minute at most
      {
        std::ifstream in(state);
        std::string   text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (text.find("restart_") != std::string::npos)
          {
            kill(child, SIGKILL);
            killed = true;
          }
        else
          usleep(10000);
      }
    if (!killed)
      kill(child, SIGKILL); // never wait for ever
    int status = 0;
    waitpid(child, &status, 0);
    if (!killed)
      return "no checkpoint was written";
    if (!WIFSIGNALED(status))
      return "the run ended before it was stopped";
    return "";
  }
  /// Run `deck` with entries replaced (`write_deck_with`) into a fresh folder
  /// demfem_NAME, expecting success; the folder.
  inline fs::path run_deck_in(const fs::path &deck, const std::string &name,
                              std::map<std::string, std::string> replace)
  {
    const fs::path dir          = fresh_dir(name);
    replace["output directory"] = dir.string();
    write_deck_with(deck, dir / "deck.in.prm", replace);
    const int code = studies::run_deck((dir / "deck.in.prm").string());
    if (code != 0)
      throw std::runtime_error("the deck " + (dir / "deck.in.prm").string() + " ended with " +
                               std::to_string(code));
    return dir;
  }

  /// A generic 2D deck of ten discs of one material, everything else at its default.
  inline const std::string minimal_generic_deck = R"(
set materials = sand
subsection material sand
  set normal stiffness = 1e6
end
subsection particles
  set count = 10
  set region = 0, 0; 0.1, 0.1
  set material = sand
end
)";

  /// The message of the DeckError that reading the deck file `file` gives ("" if it reads).
  inline std::string deck_load_error(const std::string &file)
  {
    try
      {
        studies::load_deck(file);
      }
    catch (const studies::DeckError &e)
      {
        return e.what();
      }
    return "";
  }

  /// The message of the DeckError that running the deck file `deck` gives ("" if none).
  inline std::string deck_file_error(const fs::path &deck)
  {
    try
      {
        studies::run_deck(deck.string());
      }
    catch (const studies::DeckError &e)
      {
        return e.what();
      }
    return "";
  }

  /// The message of the DeckError that `deck` with entries replaced gives
  /// ("" if none).
  inline std::string deck_error_in(const fs::path &deck, const std::string &name,
                                   std::map<std::string, std::string> replace)
  {
    const fs::path dir          = fresh_dir(name);
    replace["output directory"] = dir.string();
    write_deck_with(deck, dir / "deck.in.prm", replace);
    return deck_file_error(dir / "deck.in.prm");
  }

  /// The message of the DeckError that `deck` with the entries `replace`
  /// and, where `replace` does not set them, `defaults` gives ("" if none),
  /// run in demfem_NAME.
  inline std::string deck_error_over(const fs::path &deck, const std::map<std::string, std::string> &defaults,
                                     const std::string &name, std::map<std::string, std::string> replace)
  {
    for (const auto &[k, v] : defaults)
      replace.insert({k, v});
    return deck_error_in(deck, name, replace);
  }

  /// Sets the OpenMP thread count for a scope.
  class Threads
  {
  public:
    explicit Threads(const int n) : old_(omp_get_max_threads()), old_dynamic_(omp_get_dynamic())
    {
      omp_set_dynamic(0);
      omp_set_num_threads(n);
    }
    ~Threads()
    {
      omp_set_num_threads(old_);
      omp_set_dynamic(old_dynamic_);
    }
    Threads(const Threads &)            = delete;
    Threads &operator=(const Threads &) = delete;

  private:
    int old_, old_dynamic_;
  };
  /// A deck entry (or entries) that must be refused, the key the error names
  /// and a piece of what it says was expected.
  struct BadEntry
  {
    std::map<std::string, std::string> replace;
    std::string                        key, expected;
  };

  /// Every case's error (from `error_of(name, replace)`) names the deck file
  /// `file`, `section`, the key and what was expected.
  inline void expect_deck_errors(
      const std::function<std::string(const std::string &, std::map<std::string, std::string>)> &error_of,
      const std::string &name, const std::vector<BadEntry> &cases, const std::string &section,
      const std::string &file)
  {
    for (const auto &c : cases)
      {
        const std::string what = error_of(name, c.replace);
        SCOPED_TRACE(c.key);
        EXPECT_NE(what.find("section '" + section + "'"), std::string::npos) << what;
        EXPECT_NE(what.find("key '" + c.key + "'"), std::string::npos) << what;
        EXPECT_NE(what.find(c.expected), std::string::npos) << what;
        EXPECT_NE(what.find(file), std::string::npos) << what;
      }
  }

  /// Whether `text` holds `part`.
  inline bool has(const std::string &text, const std::string &part)
  {
    return text.find(part) != std::string::npos;
  }

#ifdef DEMFEM_EXECUTABLE
  /// What `demfem ARGS` prints on its standard output (its stderr dropped),
  /// and its exit code (-1 where it did not exit).
  inline std::pair<std::string, int> run_demfem(const std::string &args)
  {
    std::string text;
    FILE       *pipe = ::popen((std::string(DEMFEM_EXECUTABLE) + " " + args + " 2>/dev/null").c_str(), "r");
    if (!pipe)
      return {text, -1};
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;)
      text.append(buffer, n);
    const int status = ::pclose(pipe);
    return {text, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
  }

  /// Run `deck` with `entries` and a checkpoint every `interval`, in a
  /// process of its own killed as soon as the first checkpoint is written, in
  /// the fresh directory `name`, which is returned; `entries` then name it and
  /// ask for the restart. Fails the test if the run was not killed at a checkpoint.
  inline fs::path kill_at_first_checkpoint(const fs::path &deck, const std::string &name,
                                           std::map<std::string, std::string> &entries,
                                           const std::string                  &interval)
  {
    const fs::path dir             = fresh_dir(name);
    entries["output directory"]    = dir.string();
    entries["checkpoint interval"] = interval;
    write_deck_with(deck, dir / "deck.prm", entries);
    EXPECT_EQ(run_until_first_checkpoint(DEMFEM_EXECUTABLE, dir / "deck.prm", dir / "restart.state"), "");
    entries["restart"] = "true";
    return dir;
  }

  /// Run `deck` with `entries` and a checkpoint every `interval` steps, in a
  /// process of its own killed as soon as the first checkpoint is written,
  /// then restart it (`restart = true`) in this process; in the fresh
  /// directory `name`, which is returned. Fails the test if the run was not
  /// killed at a checkpoint, or the restart failed or did not say it restarted.
  inline fs::path run_killed_and_restarted(const fs::path &deck, const std::string &name,
                                           std::map<std::string, std::string> entries,
                                           const std::string                 &interval)
  {
    const fs::path dir = kill_at_first_checkpoint(deck, name, entries, interval);
    write_deck_with(deck, dir / "restart.prm", entries);
    EXPECT_EQ(studies::run_deck((dir / "restart.prm").string()), 0);
    EXPECT_NE(read(dir / "summary.json").find("\"restarted from a checkpoint\": true"), std::string::npos);
    return dir;
  }

  /// A run of `deck` with `entries` killed at its first checkpoint (one every
  /// `interval`), in the fresh directory `name`, then restarted with the
  /// entries `changed` too: the message of the DeckError the restart gives
  /// (a state of other entries must be refused, naming the key 'restart').
  inline std::string restart_with_other_entries(const fs::path &deck, const std::string &name,
                                                std::map<std::string, std::string>        entries,
                                                const std::string                        &interval,
                                                const std::map<std::string, std::string> &changed)
  {
    const fs::path dir = kill_at_first_checkpoint(deck, name, entries, interval);
    for (const auto &[k, v] : changed)
      entries[k] = v;
    write_deck_with(deck, dir / "restart.prm", entries);
    return deck_file_error(dir / "restart.prm");
  }

  /// A finished run left no checkpoint in `dir`: no restart.state, no .model file.
  inline void expect_no_checkpoints(const fs::path &dir)
  {
    EXPECT_FALSE(fs::exists(dir / "restart.state"));
    for (const auto &e : fs::directory_iterator(dir))
      EXPECT_NE(e.path().extension(), ".model") << e.path();
  }

  inline void expect_same_results(const fs::path &a, const fs::path &b, const std::vector<std::string> &files,
                                  const std::vector<std::string> &summary_keys);

  /// `deck` with `entries` run on one thread and on two gives the same bytes
  /// of `files` and values of the summary `keys`; killed at its first
  /// checkpoint (one every `interval`) and restarted, the same again and no
  /// checkpoint left at the end; a restart with the entries `other` changed
  /// is refused naming the key 'restart'. In folders demfem_NAME_...; returns
  /// the one-thread run's.
  inline fs::path expect_threads_and_restart_agree(const fs::path &deck, const std::string &name,
                                                   const std::map<std::string, std::string> &entries,
                                                   const std::string                        &interval,
                                                   const std::vector<std::string>           &files,
                                                   const std::vector<std::string>           &keys,
                                                   const std::map<std::string, std::string> &other)
  {
    fs::path one, two;
    {
      Threads t(1);
      one = run_deck_in(deck, name + "_threads_1", entries);
    }
    {
      Threads t(2);
      two = run_deck_in(deck, name + "_threads_2", entries);
    }
    expect_same_results(one, two, files, keys);
    const fs::path restarted = run_killed_and_restarted(deck, name + "_restart", entries, interval);
    expect_same_results(one, restarted, files, keys);
    expect_no_checkpoints(restarted);
    const std::string refused = restart_with_other_entries(deck, name + "_restart_other", entries, interval,
                                                           other);
    EXPECT_NE(refused.find("key 'restart'"), std::string::npos) << refused;
    return one;
  }
#endif

  /// The summary.json of `dir` with what times the run or says how it ran
  /// (wall clock, steps per second, threads, peak memory and the particles it
  /// is counted per, whether it was restarted, its folder) blanked: what two runs of one deck must agree on
  /// to the byte.
  inline std::string comparable_summary(const fs::path &dir)
  {
    std::string       s      = read(dir / "summary.json");
    const std::string folder = dir.string();
    for (auto at = s.find(folder); at != std::string::npos; at = s.find(folder, at))
      s.replace(at, folder.size(), "<folder>");
    static const std::regex how("\"([^\"]*wall clock[^\"]*|steps per second|restarted from a checkpoint|"
                                "threads|peak memory[^\"]*|particles of the largest model)\": [^,}\n]*");
    return std::regex_replace(s, how, "\"$1\": -");
  }

  /// The files (paths relative to the two directories) are equal byte for
  /// byte, the summaries too (comparable_summary()), and so, to say which, the
  /// values of the summary keys.
  inline void expect_same_results(const fs::path &a, const fs::path &b, const std::vector<std::string> &files,
                                  const std::vector<std::string> &summary_keys)
  {
    for (const auto &file : files)
      EXPECT_EQ(read(a / file), read(b / file)) << file;
    const std::string summary_a = read(a / "summary.json"), summary_b = read(b / "summary.json");
    for (const auto &key : summary_keys)
      EXPECT_EQ(values(summary_a, key), values(summary_b, key)) << key;
    EXPECT_EQ(comparable_summary(a), comparable_summary(b)) << a << " and " << b;
  }
  /// A coupled study's ParaView series `paraview/coupled.pvd` in `dir`: the
  /// far field (part 0) and the particles (part 1) at each time, each file
  /// there, the last particle file with `particles` points. Returns the
  /// number of times.
  inline std::size_t expect_coupled_series(const fs::path &dir, const std::size_t particles)
  {
    const std::string pvd      = read(dir / "paraview/coupled.pvd");
    std::size_t       parts[2] = {0, 0};
    std::string       last;
    for (std::size_t at = pvd.find("part=\""); at != std::string::npos; at = pvd.find("part=\"", at + 1))
      {
        const char part = pvd[at + 6];
        EXPECT_TRUE(part == '0' || part == '1') << pvd;
        if (part != '0' && part != '1')
          return 0;
        ++parts[part - '0'];
        const std::size_t file = pvd.find("file=\"", at) + 6;
        const std::string name = pvd.substr(file, pvd.find('"', file) - file);
        EXPECT_TRUE(fs::exists(dir / "paraview" / name)) << name;
        if (part == '1')
          last = name;
      }
    EXPECT_EQ(parts[0], parts[1]);
    EXPECT_NE(read(dir / "paraview" / last).find("NumberOfPoints=\"" + std::to_string(particles) + "\""),
              std::string::npos);
    return parts[1];
  }
} // namespace study_test
