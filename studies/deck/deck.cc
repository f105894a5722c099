#include <studies/deck/deck.h>

#include <algorithm>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <regex>
#include <sstream>

namespace studies
{
  std::vector<std::string> split(const std::string &s, const char separator)
  {
    std::vector<std::string> out;
    std::string              item;
    std::istringstream       in(s);
    while (std::getline(in, item, separator))
      {
        const auto b = item.find_first_not_of(" \t");
        const auto e = item.find_last_not_of(" \t");
        out.push_back(b == std::string::npos ? "" : item.substr(b, e - b + 1));
      }
    if (out.size() == 1 && out[0].empty())
      out.clear();
    return out;
  }

  namespace
  {
    /// Includes nest at most this deep (a deck that includes itself is refused
    /// before it gets there).
    constexpr std::size_t max_include_depth = 16;

    std::string trim(const std::string &s)
    {
      const auto b = s.find_first_not_of(" \t\r");
      const auto e = s.find_last_not_of(" \t\r");
      return b == std::string::npos ? "" : s.substr(b, e - b + 1);
    }

    /// A line without its comment, trimmed, its blanks collapsed to one space.
    std::string content_of(const std::string &line)
    {
      std::string out;
      for (const char c : line.substr(0, line.find('#')))
        {
          const char d = c == '\t' || c == '\r' ? ' ' : c;
          if (d != ' ' || (!out.empty() && out.back() != ' '))
            out += d;
        }
      return trim(out);
    }

    /// The rest of `line` if it starts with keyword `word` (lower or upper case,
    /// as deal.II reads it) followed by a blank, or `end` alone.
    bool keyword(const std::string &line, const std::string &word, std::string &rest)
    {
      std::string upper = word;
      for (auto &c : upper)
        c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      for (const auto &w : {word, upper})
        if (line == w || line.compare(0, w.size() + 1, w + " ") == 0)
          {
            rest = trim(line.substr(w.size()));
            return true;
          }
      return false;
    }

    std::string joined(const std::vector<std::string> &path)
    {
      std::string s;
      for (const auto &p : path)
        s += (s.empty() ? "" : " / ") + p;
      return s;
    }

    std::string section_name(const std::vector<std::string> &path)
    {
      return path.empty() ? "top level" : "section '" + joined(path) + "'";
    }
  } // namespace

  void Deck::read_lines(const std::string &file, std::vector<std::string> &stack, const std::string &from)
  {
    namespace fs = std::filesystem;
    std::error_code   ec;
    const std::string id = fs::weakly_canonical(fs::path(file), ec).string();
    if (std::find(stack.begin(), stack.end(), id) != stack.end())
      {
        std::string cycle;
        for (auto it = std::find(stack.begin(), stack.end(), id); it != stack.end(); ++it)
          cycle += fs::path(*it).filename().string() + " -> ";
        throw DeckError("bad deck " + from + ": 'include " + file + "' makes a cycle of includes (" + cycle +
                        fs::path(id).filename().string() + "); a deck cannot include itself");
      }
    if (stack.size() >= max_include_depth)
      throw DeckError("bad deck " + from + ": includes nested more than " +
                      std::to_string(max_include_depth) + " files deep");
    std::ifstream in(file, std::ios::binary);
    if (!in)
      throw DeckError(stack.empty() ? "cannot open deck file '" + file + "'"
                                    : "bad deck " + from + ": cannot open included file '" + file + "'");
    stack.push_back(id);
    std::string   text;
    unsigned long number    = 0;
    bool          continued = false; // the line before ended in '\'
    while (std::getline(in, text))
      {
        ++number;
        for (const char c : text)
          if ((static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r') || c == 0x7f)
            {
              char code[8];
              std::snprintf(code, sizeof code, "0x%02x",
                            static_cast<unsigned>(static_cast<unsigned char>(c)));
              throw DeckError("bad deck " + file + ", line " + std::to_string(number) +
                              ": a byte that is not text (" + code + "); a deck is a text file");
            }
        const std::string content = content_of(text);
        std::string       target;
        if (!continued && keyword(content, "include", target))
          {
            if (target.empty())
              throw DeckError("bad deck " + file + ", line " + std::to_string(number) +
                              ": 'include' names no file");
            // Relative to the including deck's folder; else as given (deal.II's rule).
            const fs::path relative = fs::path(file).parent_path() / target;
            const bool     here     = fs::path(target).is_relative() && fs::exists(relative, ec);
            read_lines(here ? relative.string() : target, stack, file + ", line " + std::to_string(number));
          }
        else
          lines_.push_back({text, file, number, ""});
        const std::string t = trim(text);
        continued           = !t.empty() && t.back() == '\\';
      }
    stack.pop_back();
  }

  void Deck::check_lines()
  {
    struct Set
    {
      std::string   value, file;
      unsigned long line;
    };
    struct Opened
    {
      std::string   file;
      unsigned long line;
    };
    std::map<std::string, Set>    set;    // by section path and key
    std::map<std::string, Opened> closed; // sections already closed, by path
    std::vector<std::string>      path;
    std::vector<Opened>           opened;
    std::string                   pending; // a line continued with '\'
    for (auto &l : lines_)
      {
        l.section             = section_name(path);
        const std::string raw = trim(l.text);
        if (!raw.empty() && raw.back() == '\\')
          {
            pending += raw.substr(0, raw.size() - 1);
            continue;
          }
        const std::string content = content_of(pending + raw);
        pending.clear();
        const std::string where = "bad deck " + l.file + ", line " + std::to_string(l.line) + ", " +
                                  l.section;
        std::string rest;
        if (keyword(content, "subsection", rest))
          {
            path.push_back(rest);
            const auto done = closed.find(joined(path));
            if (done != closed.end() && done->second.file == l.file)
              throw DeckError("bad deck " + l.file + ", line " + std::to_string(l.line) + ": subsection '" +
                              joined(path) + "' opened a second time (first at line " +
                              std::to_string(done->second.line) + "); give each section once");
            opened.push_back({l.file, l.line});
            sections_.insert(joined(path));
          }
        else if (keyword(content, "end", rest) && rest.empty())
          {
            if (!path.empty())
              {
                closed[joined(path)] = opened.back();
                path.pop_back();
                opened.pop_back();
              }
          }
        else if (keyword(content, "set", rest))
          {
            const auto eq = rest.find('=');
            if (eq == std::string::npos)
              continue; // deal.II names the missing '='
            const std::string key   = trim(rest.substr(0, eq));
            const std::string value = trim(rest.substr(eq + 1));
            const auto [it, fresh]  = set.insert({joined(path) + '\x1f' + key, {value, l.file, l.line}});
            if (!fresh)
              {
                // A value from an included file may be overridden by the deck that
                // includes it; one file giving a key twice is a mistake.
                if (it->second.file == l.file && it->second.value != value)
                  throw DeckError(where + ", key '" + key + "': set twice, to '" + it->second.value +
                                  "' at line " + std::to_string(it->second.line) + " and to '" + value +
                                  "' here; give each key once");
                it->second = {value, l.file, l.line};
              }
          }
      }
  }

  void Deck::parse(const bool skip_undefined)
  {
    lines_.clear();
    sections_.clear();
    std::vector<std::string> stack;
    read_lines(file_, stack, file_);
    check_lines();
    std::string text;
    for (const auto &l : lines_)
      text += l.text + "\n";
    std::istringstream in(text);
    try
      {
        prm_.parse_input(in, file_, "", skip_undefined);
      }
    catch (const std::exception &e)
      {
        // deal.II names the line of the expanded text; name the file and line it
        // came from and the section it is in, and drop the noise.
        std::string      what = e.what();
        std::smatch      m;
        std::string      where = file_;
        const std::regex line_re("Line <([0-9]+)>");
        std::string      detail = what;
        if (std::regex_search(what, m, line_re))
          {
            const unsigned long line = std::stoul(m[1]);
            if (line >= 1 && line <= lines_.size())
              {
                const auto &l = lines_[line - 1];
                where         = l.file + ", line " + std::to_string(l.line) + ", " + l.section;
              }
            detail = m.suffix();
            // " of file <FILE>:" (some messages lack the '>')
            const std::string named = " of file <" + file_;
            if (detail.compare(0, named.size(), named) == 0)
              detail = detail.substr(named.size());
            detail = detail.substr(std::min(detail.size(), detail.find_first_not_of(">: ")));
          }
        for (const char *end : {"\n--------", "Stacktrace"})
          {
            const auto tail = detail.find(end);
            if (tail != std::string::npos)
              detail = detail.substr(0, tail);
          }
        // One line: deal.II spreads its message over several indented lines.
        detail = trim(std::regex_replace(detail, std::regex("\\s+"), " "));
        throw DeckError("bad deck " + where + ": " + detail);
      }
    parsed_ = true;
  }

  bool Deck::has_section(const std::string &section) const { return sections_.count(section) != 0; }

  double physical_limit(const std::string &unit)
  {
    // Magnitudes no granular model reaches: a kilometre-scale slope is 1e3 m,
    // diamond's modulus 1.2e12 Pa, a density scaled for quasi-static runs 1e9
    // kg/m^3. A value beyond is a slip of the keyboard, and would overflow the
    // time step, the cell grid or the particle count.
    static const std::map<std::string, double> limits = {{"m", 1e6},
                                                         {"m (any scale)", 1e6},
                                                         {"mean diameters", 1e6},
                                                         {"diameters", 1e6},
                                                         {"Pa", 1e13},
                                                         {"Pa/m", 1e13},
                                                         {"N/m", 1e16},
                                                         {"N", 1e16},
                                                         {"kg/m^3", 1e13},
                                                         {"m/s", 1e6},
                                                         {"m/s^2", 1e6},
                                                         {"1/s", 1e12},
                                                         {"s", 1e9},
                                                         {"s (wall clock)", 1e9},
                                                         {"rad/s", 1e9},
                                                         {"Hz", 1e9},
                                                         {"g", 1e3},
                                                         {"steps", 1e15},
                                                         {"frames", 1e9},
                                                         {"elements", 1e9}};
    const auto                                 it     = limits.find(unit);
    return it == limits.end() ? 0 : it->second;
  }

  namespace
  {
    /// A real pattern bounded by the unit's physical limit where it is declared
    /// wider (an unbounded "[0, MAX_DOUBLE]" becomes "[0, limit]").
    std::unique_ptr<dealii::Patterns::PatternBase> bounded(const dealii::Patterns::PatternBase &pattern,
                                                           const std::string                   &unit,
                                                           const std::string                   &default_value)
    {
      const double      limit = physical_limit(unit);
      std::smatch       m;
      const std::string text = pattern.description(dealii::Patterns::PatternBase::Machine);
      if (limit > 0 &&
          std::regex_match(text, m, std::regex("\\[Double (\\S+)\\.\\.\\.(\\S+) \\(inclusive\\)\\]")))
        {
          const auto value = [](const std::string &v) {
            const double big = std::numeric_limits<double>::max();
            return v == "MAX_DOUBLE" ? big : v == "-MAX_DOUBLE" ? -big : std::stod(v);
          };
          const double lower = value(m[1]), upper = value(m[2]);
          double       given = 0;
          try
            {
              given = std::abs(std::stod(default_value));
            }
          catch (const std::exception &)
            {
            }
          if ((upper > limit || lower < -limit) && given <= limit)
            return std::make_unique<dealii::Patterns::Double>(std::max(lower, -limit),
                                                              std::min(upper, limit));
        }
      return pattern.clone();
    }
  } // namespace

  void Deck::declare(const std::string &name, const std::string &default_value,
                     const dealii::Patterns::PatternBase &given_pattern, const std::string &unit,
                     const std::string &description)
  {
    const std::string doc     = unit.empty() || unit == "-" ? description : description + " [" + unit + "]";
    const auto        limited = bounded(given_pattern, unit, default_value);
    const auto       &pattern = *limited;
    prm_.declare_entry(name, default_value, pattern, doc);
    std::string section;
    for (const auto &p : path_)
      section += (section.empty() ? "" : " / ") + p;
    declared_.push_back({section, name, default_value,
                         pattern.description(dealii::Patterns::PatternBase::Text), unit.empty() ? "-" : unit,
                         description});
  }

  void Deck::declare(const dem::EntrySpec &e)
  {
    using K = dem::EntrySpec::Kind;
    switch (e.kind)
      {
      case K::real:
        declare(e.name, e.default_value, dealii::Patterns::Double(e.minimum, e.maximum), e.unit,
                e.description);
        break;
      case K::integer:
        declare(e.name, e.default_value,
                dealii::Patterns::Integer(static_cast<int>(std::max(e.minimum, -2e9)),
                                          static_cast<int>(std::min(e.maximum, 2e9))),
                e.unit, e.description);
        break;
      case K::boolean:
        declare(e.name, e.default_value, dealii::Patterns::Bool(), e.unit, e.description);
        break;
      case K::selection:
        declare(e.name, e.default_value, dealii::Patterns::Selection(e.choices), e.unit, e.description);
        break;
      case K::text:
        declare(e.name, e.default_value, dealii::Patterns::Anything(), e.unit, e.description);
        break;
      }
  }

  void Deck::enter(const std::string &section)
  {
    prm_.enter_subsection(section);
    path_.push_back(section);
  }

  void Deck::leave()
  {
    prm_.leave_subsection();
    path_.pop_back();
  }

  bool Deck::declares(const std::vector<std::string> &sections, const std::string &name) const
  {
    std::string section;
    for (const auto &p : sections)
      section += (section.empty() ? "" : " / ") + p;
    return std::any_of(declared_.begin(), declared_.end(),
                       [&](const Declared &d) { return d.section == section && d.name == name; });
  }

  std::string Deck::section() const
  {
    std::string s;
    for (const auto &p : path_)
      s += (s.empty() ? "" : " / ") + p;
    return s.empty() ? "top level" : "section '" + s + "'";
  }

  std::string Deck::get_path(const std::string &name) const
  {
    const std::string file = get(name);
    if (file.empty() || file[0] == '/')
      return file;
    const auto slash = file_.find_last_of('/');
    return (slash == std::string::npos ? std::string(".") : file_.substr(0, slash)) + "/" + file;
  }

  void Deck::fail(const std::string &name, const std::string &expected) const
  {
    std::string value;
    try
      {
        value = prm_.get(name);
      }
    catch (...)
      {
      }
    throw DeckError("bad deck " + file_ + ", " + section() + ", key '" + name + "': expected " + expected +
                    ", got '" + value + "'");
  }

  void Deck::print_reference(std::ostream &out) const
  {
    std::string section = "\x01";
    for (const auto &e : declared_)
      {
        if (e.section != section)
          {
            section = e.section;
            out << "\n" << (section.empty() ? "top level" : "subsection " + section) << "\n";
          }
        out << "  set " << e.name << " = " << e.default_value << "\n"
            << "      allowed: " << e.allowed << "\n"
            << "      unit:    " << e.unit << "\n"
            << "      " << e.description << "\n";
      }
  }

  double Deck::limit_of(const std::string &name) const
  {
    const std::string section = joined(path_);
    for (const auto &d : declared_)
      if (d.section == section && d.name == name)
        return physical_limit(d.unit);
    return 0;
  }

  double Deck::checked(const std::string &name, const double value, const std::string &expected) const
  {
    const double limit = limit_of(name);
    if (!std::isfinite(value) || (value != 0 && !std::isnormal(value)))
      fail(name, expected + " (finite, 0 or of magnitude above 2.2e-308)");
    if (limit > 0 && std::abs(value) > limit)
      {
        std::ostringstream bound;
        bound << limit;
        fail(name, expected + " of magnitude at most " + bound.str() + " (beyond any granular model)");
      }
    return value;
  }

  double Deck::get_double(const std::string &name) const
  {
    double value = 0;
    try
      {
        value = prm_.get_double(name);
      }
    catch (const std::exception &)
      {
        fail(name, "a number, 0 or of magnitude 2.2e-308 to 1.8e308");
      }
    return checked(name, value, "a number");
  }

  long Deck::get_integer(const std::string &name) const
  {
    try
      {
        return prm_.get_integer(name);
      }
    catch (const std::exception &)
      {
        fail(name, "an integer");
      }
  }

  bool Deck::get_bool(const std::string &name) const
  {
    try
      {
        return prm_.get_bool(name);
      }
    catch (const std::exception &)
      {
        fail(name, "true or false");
      }
  }
  std::string Deck::get(const std::string &name) const { return prm_.get(name); }

  std::vector<double> Deck::get_numbers(const std::string &name) const
  {
    std::vector<double> out;
    for (const auto &item : split(prm_.get(name), ','))
      {
        try
          {
            std::size_t used = 0;
            out.push_back(std::stod(item, &used));
            if (used != item.size() || item.find_first_of("xXnN") != std::string::npos)
              throw std::invalid_argument(item);
          }
        catch (const std::exception &)
          {
            fail(name, "a comma-separated list of numbers");
          }
        checked(name, out.back(), "a comma-separated list of numbers");
      }
    return out;
  }

  std::vector<std::uint64_t> Deck::get_ids(const std::string &name) const
  {
    constexpr std::uint64_t largest = std::uint64_t(1) << 53, most = 10000000;
    const std::string expected = "particle ids from 1 to 2^53 and ranges 'a-b' (a <= b), comma separated, "
                                 "at most ten million in all";
    std::vector<std::uint64_t> out;
    const auto                 id = [&](const std::string &text) {
      if (text.empty() || text.size() > 16 || text.find_first_not_of("0123456789") != std::string::npos)
        fail(name, expected);
      const std::uint64_t v = std::stoull(text);
      if (v < 1 || v > largest)
        fail(name, expected);
      return v;
    };
    for (const auto &item : split(prm_.get(name), ','))
      {
        const auto range = split(item, '-'); // trimmed: "10 - 11" is a range
        if (!item.empty() && item.back() == '-')
          fail(name, expected);
        if (range.size() == 1)
          {
            out.push_back(id(range[0]));
            continue;
          }
        if (range.size() != 2)
          fail(name, expected);
        const auto first = id(range[0]), last = id(range[1]);
        if (first > last || last - first >= most || out.size() + (last - first + 1) > most)
          fail(name, expected);
        for (std::uint64_t v = first; v <= last; ++v)
          out.push_back(v);
      }
    if (out.size() > most)
      fail(name, expected);
    return out;
  }

  std::vector<std::string> Deck::get_names(const std::string &name) const
  {
    return split(prm_.get(name), ',');
  }

  template <int dim>
  dem::Vector<dim> Deck::get_vector(const std::string &name) const
  {
    const auto v = get_numbers(name);
    if (v.size() != dim)
      fail(name, std::to_string(dim) + " comma-separated numbers (a " + std::to_string(dim) + "D vector)");
    dem::Vector<dim> out;
    for (int d = 0; d < dim; ++d)
      out[d] = v[d];
    return out;
  }

  template <int dim>
  std::vector<dem::Vector<dim>> Deck::get_points(const std::string &name) const
  {
    std::vector<dem::Vector<dim>> out;
    for (const auto &point : split(prm_.get(name), ';'))
      {
        const auto c = split(point, ',');
        if (c.size() != dim)
          fail(name, "points separated by ';', each of " + std::to_string(dim) + " comma-separated numbers");
        dem::Vector<dim> x;
        for (int d = 0; d < dim; ++d)
          {
            try
              {
                std::size_t used = 0;
                x[d]             = std::stod(c[d], &used);
                if (used != c[d].size() || c[d].find_first_of("xXnN") != std::string::npos)
                  throw std::invalid_argument(c[d]);
              }
            catch (const std::exception &)
              {
                fail(name, "numbers in the point list");
              }
            checked(name, x[d], "numbers in the point list");
          }
        out.push_back(x);
      }
    return out;
  }

  template dem::Vector<2>              Deck::get_vector<2>(const std::string &) const;
  template dem::Vector<3>              Deck::get_vector<3>(const std::string &) const;
  template std::vector<dem::Vector<2>> Deck::get_points<2>(const std::string &) const;
  template std::vector<dem::Vector<3>> Deck::get_points<3>(const std::string &) const;
  // Pebbles of a clump template: x, y[, z], radius.
  template std::vector<dem::Vector<4>> Deck::get_points<4>(const std::string &) const;
} // namespace studies
