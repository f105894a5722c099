// Mutants of the example decks for the deck fuzz tests: what a careless or
// hostile user makes of a deck (wrong values, misspelt keys, lost lines, bytes
// that are not text), each of which must read or be refused cleanly.
#pragma once

#include <studies/deck/deck.h>
#include <studies/study_runner.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace deck_fuzz
{
  namespace fs = std::filesystem;

  /// The example decks of studies/ (sorted: the same mutants on every machine).
  inline std::vector<fs::path> example_decks(const fs::path &source)
  {
    std::vector<fs::path> decks;
    for (const auto &entry : fs::recursive_directory_iterator(source / "studies"))
      if (entry.path().extension() == ".prm")
        decks.push_back(entry.path());
    std::sort(decks.begin(), decks.end());
    return decks;
  }

  inline std::vector<std::string> lines_of(const std::string &text)
  {
    std::vector<std::string> lines;
    std::istringstream       in(text);
    for (std::string l; std::getline(in, l);)
      lines.push_back(l);
    return lines;
  }

  inline std::string joined(const std::vector<std::string> &lines)
  {
    std::string s;
    for (const auto &l : lines)
      s += l + "\n";
    return s;
  }

  /// One mutation of `text` drawn from `random`; `self` is the mutant's own
  /// file name (for an include of itself). `kind` says which.
  inline std::string mutate(const std::string &text, std::mt19937_64 &random, const std::string &self,
                            std::string &kind)
  {
    auto                     lines = lines_of(text);
    std::vector<std::size_t> sets;
    for (std::size_t k = 0; k < lines.size(); ++k)
      if (lines[k].find("set ") != std::string::npos && lines[k].find('=') != std::string::npos &&
          lines[k].find('#') == std::string::npos)
        sets.push_back(k);
    const auto pick = [&](const std::size_t n) {
      return static_cast<std::size_t>(random() % std::max<std::size_t>(n, 1));
    };
    static const std::vector<std::string> values = {
        "nan", "inf",   "-inf", "-1",    "0",    "1e308", "-1e308", "1e-320", "abc",
        "",    "1,2,3", "0x10", "1e400", "true", "1;2;3", "-0",     "1e-300", std::string(5000, '9'),
        "'",   "\\"};
    if (sets.empty() || lines.empty())
      {
        kind = "empty";
        return "";
      }
    switch (random() % 11)
      {
      case 0: // a value out of range or of the wrong type
      case 1:
        {
          auto       &line = lines[sets[pick(sets.size())]];
          const auto  eq   = line.find('=');
          const auto &v    = values[pick(values.size())];
          kind             = "value";
          line             = line.substr(0, eq + 1) + " " + v;
          break;
        }
      case 2: // a misspelt key
        {
          auto      &line = lines[sets[pick(sets.size())]];
          const auto at   = line.find("set ") + 4 +
                          pick(std::max<std::size_t>(line.find('=') - line.find("set ") - 5, 1));
          kind = "misspelt key";
          line.erase(at, 1);
          break;
        }
      case 3: // a line lost
        kind = "line deleted";
        lines.erase(lines.begin() + static_cast<long>(pick(lines.size())));
        break;
      case 4: // a key given twice with another value
        {
          const auto  k    = sets[pick(sets.size())];
          std::string copy = lines[k].substr(0, lines[k].find('=') + 1) + " " + values[pick(values.size())];
          kind             = "key twice";
          lines.insert(lines.begin() + static_cast<long>(k) + 1, copy);
          break;
        }
      case 5: // truncated
        {
          kind = "truncated";
          return text.substr(0, pick(text.size()));
        }
      case 6: // bytes that are not text
        {
          std::string out = text;
          kind            = "binary bytes";
          for (int b = 0; b < 8; ++b)
            out.insert(pick(out.size()), 1, static_cast<char>(random() % 256));
          return out;
        }
      case 7: // an unknown section
        kind = "unknown section";
        lines.insert(lines.begin() + static_cast<long>(pick(lines.size())),
                     "subsection no such section\nend");
        break;
      case 8: // an 'end' lost or added
        {
          kind           = "unbalanced section";
          const auto end = std::find_if(lines.begin() + static_cast<long>(pick(lines.size())), lines.end(),
                                        [](const std::string &l) {
                                          return l.find("end") != std::string::npos;
                                        });
          if (end != lines.end())
            lines.erase(end);
          else
            lines.push_back("end");
          break;
        }
      case 9: // an include of itself
        kind = "includes itself";
        lines.insert(lines.begin() + static_cast<long>(pick(lines.size())), "include " + self);
        break;
      default: // a listed name without its section
        {
          kind = "name without a section";
          for (auto &l : lines)
            if (l.find("set materials") != std::string::npos || l.find("set walls") != std::string::npos)
              {
                l += ", ghost";
                break;
              }
          break;
        }
      }
    return joined(lines);
  }

  /// How the mutants ended.
  struct Outcomes
  {
    std::size_t              read = 0, refused = 0;
    std::vector<std::string> unclean; ///< mutants that failed without a DeckError, with what they said
    std::map<std::string, std::size_t> by_kind;
  };

  /// Read `count` mutants of the example decks (one mutation each, drawn from
  /// `seed`) in `folder`; every one must read or be refused with a DeckError
  /// that names its file.
  inline Outcomes read_mutants(const fs::path &source, const fs::path &folder, const std::size_t count,
                               const std::uint64_t seed)
  {
    const auto      decks = example_decks(source);
    std::mt19937_64 random(seed);
    Outcomes        outcomes;
    fs::create_directories(folder);
    for (std::size_t k = 0; k < count && !decks.empty(); ++k)
      {
        const auto &deck = decks[k % decks.size()];
        std::string text;
        {
          std::ifstream in(deck, std::ios::binary);
          text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        }
        const std::string name = "mutant_" + std::to_string(k) + ".prm";
        std::string       kind;
        const std::string mutant = mutate(text, random, name, kind);
        const fs::path    file   = folder / name;
        std::ofstream(file, std::ios::binary) << mutant;
        ++outcomes.by_kind[kind];
        try
          {
            studies::load_deck(file.string());
            ++outcomes.read;
          }
        catch (const studies::DeckError &e)
          {
            const std::string what = e.what();
            if (what.find(file.string()) == std::string::npos)
              outcomes.unclean.push_back(file.string() + " (" + kind + ", from " + deck.filename().string() +
                                         "): a refusal that does not name the file: " + what);
            else
              ++outcomes.refused;
          }
        catch (const std::exception &e)
          {
            outcomes.unclean.push_back(file.string() + " (" + kind + ", from " + deck.filename().string() +
                                       "): " + e.what());
          }
        fs::remove(file);
      }
    return outcomes;
  }

  /// Read `count` mutants drawn from `seed` in the fresh folder `folder`,
  /// print the outcomes and fail for every mutant that was not read or
  /// refused naming its file.
  inline Outcomes expect_mutants_read_or_refused(const fs::path &source, const fs::path &folder,
                                                 const std::size_t count, const std::uint64_t seed);

  /// The outcomes as the test prints them.
  inline std::string report(const Outcomes &o)
  {
    std::ostringstream s;
    s << o.read + o.refused + o.unclean.size() << " mutants: " << o.read << " read, " << o.refused
      << " refused naming the file, " << o.unclean.size() << " unclean; by mutation:";
    for (const auto &[kind, n] : o.by_kind)
      s << " " << kind << " " << n << ";";
    return s.str();
  }

  inline Outcomes expect_mutants_read_or_refused(const fs::path &source, const fs::path &folder,
                                                 const std::size_t count, const std::uint64_t seed)
  {
    const auto outcomes = read_mutants(source, folder, count, seed);
    std::cout << report(outcomes) << "\n";
    EXPECT_EQ(outcomes.read + outcomes.refused, count);
    for (const auto &u : outcomes.unclean)
      ADD_FAILURE() << u;
    return outcomes;
  }
} // namespace deck_fuzz
