#include <studies/deck/deck.h>

#include <algorithm>

#include <fstream>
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
    /// The subsection path at line `line` (1-based) of a deck file.
    std::string section_at_line(const std::string &file, const unsigned long line)
    {
      std::ifstream            in(file);
      std::vector<std::string> path;
      std::string              text;
      for (unsigned long l = 1; l < line && std::getline(in, text); ++l)
        {
          const auto words = split(text.substr(0, text.find('#')), ' ');
          if (words.empty())
            continue;
          if (words[0] == "subsection")
            {
              std::string name;
              for (std::size_t w = 1; w < words.size(); ++w)
                if (!words[w].empty())
                  name += (name.empty() ? "" : " ") + words[w];
              path.push_back(name);
            }
          else if (words[0] == "end" && !path.empty())
            path.pop_back();
        }
      std::string s;
      for (const auto &p : path)
        s += (s.empty() ? "" : " / ") + p;
      return s.empty() ? "top level" : "section '" + s + "'";
    }
  } // namespace

  void Deck::parse(const bool skip_undefined)
  {
    {
      std::ifstream test(file_);
      if (!test)
        throw DeckError("cannot open deck file '" + file_ + "'");
    }
    try
      {
        prm_.parse_input(file_, "", skip_undefined, true);
      }
    catch (const std::exception &e)
      {
        // deal.II names the line; add the section it is in and drop the noise.
        std::string      what = e.what();
        std::smatch      m;
        std::string      where = file_;
        const std::regex line_re("Line <([0-9]+)>");
        if (std::regex_search(what, m, line_re))
          {
            const unsigned long line = std::stoul(m[1]);
            where += ", line " + std::to_string(line) + ", " + section_at_line(file_, line);
          }
        const auto  start  = what.find("Line <");
        std::string detail = start == std::string::npos ? what : what.substr(start);
        for (const char *end : {"\n--------", "Stacktrace"})
          {
            const auto tail = detail.find(end);
            if (tail != std::string::npos)
              detail = detail.substr(0, tail);
          }
        // One line: deal.II spreads its message over several indented lines.
        detail = std::regex_replace(detail, std::regex("\\s+"), " ");
        throw DeckError("bad deck " + where + ": " + detail);
      }
    parsed_ = true;
  }

  void Deck::declare(const std::string &name, const std::string &default_value,
                     const dealii::Patterns::PatternBase &pattern, const std::string &unit,
                     const std::string &description)
  {
    const std::string doc = unit.empty() || unit == "-" ? description : description + " [" + unit + "]";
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

  double      Deck::get_double(const std::string &name) const { return prm_.get_double(name); }
  long        Deck::get_integer(const std::string &name) const { return prm_.get_integer(name); }
  bool        Deck::get_bool(const std::string &name) const { return prm_.get_bool(name); }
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
            if (used != item.size())
              throw std::invalid_argument(item);
          }
        catch (const std::exception &)
          {
            fail(name, "a comma-separated list of numbers");
          }
      }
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
                x[d] = std::stod(c[d]);
              }
            catch (const std::exception &)
              {
                fail(name, "numbers in the point list");
              }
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
