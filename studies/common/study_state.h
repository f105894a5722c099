// The state a study carries between steps, written exactly as text (doubles as
// hexadecimal floats) so that a restarted run continues bit for bit.
#pragma once

#include <dem/simulation.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace studies
{
  class StateOut
  {
  public:
    StateOut &operator<<(const double x)
    {
      s_ << std::hexfloat << x << std::defaultfloat << ' ';
      return *this;
    }
    StateOut &operator<<(const std::int64_t x)
    {
      s_ << x << ' ';
      return *this;
    }
    StateOut &operator<<(const int x) { return *this << static_cast<std::int64_t>(x); }
    /// Counts and steps (std::size_t is std::uint64_t on the platforms built for).
    StateOut &operator<<(const std::size_t x) { return *this << static_cast<std::int64_t>(x); }
    /// A string as its length, then its bytes.
    StateOut &operator<<(const std::string &x)
    {
      s_ << x.size() << ' ' << x << ' ';
      return *this;
    }
    template <typename T>
    StateOut &operator<<(const std::vector<T> &v)
    {
      *this << v.size();
      for (const auto &x : v)
        *this << x;
      s_ << '\n';
      return *this;
    }
    std::string str() const { return s_.str(); }

  private:
    std::ostringstream s_;
  };

  class StateIn
  {
  public:
    /// Read `text`; errors name `source`.
    StateIn(std::string text, std::string source) : text_(std::move(text)), source_(std::move(source)) {}

    StateIn &operator>>(double &x)
    {
      const std::string t   = token();
      char             *end = nullptr;
      x                     = std::strtod(t.c_str(), &end);
      if (end == t.c_str() || *end != '\0')
        fail("a number");
      return *this;
    }
    StateIn &operator>>(std::int64_t &x)
    {
      const std::string t   = token();
      char             *end = nullptr;
      x                     = std::strtoll(t.c_str(), &end, 10);
      if (end == t.c_str() || *end != '\0')
        fail("an integer");
      return *this;
    }
    StateIn &operator>>(int &x) { return read_integer(x); }
    StateIn &operator>>(std::size_t &x) { return read_integer(x); }
    StateIn &operator>>(std::string &x)
    {
      std::size_t n = 0;
      *this >> n;
      if (at_ + n > text_.size())
        fail("a string");
      x = text_.substr(at_, n);
      at_ += n;
      return *this;
    }
    template <typename T>
    StateIn &operator>>(std::vector<T> &v)
    {
      std::size_t n = 0;
      *this >> n;
      if (n > text_.size())
        fail("a list");
      v.resize(n);
      for (auto &x : v)
        *this >> x;
      return *this;
    }
    [[noreturn]] void fail(const std::string &what) const
    {
      throw std::runtime_error(source_ + " is not a state file of this study (expected " + what +
                               " at byte " + std::to_string(at_) + ")");
    }

  private:
    template <typename T>
    StateIn &read_integer(T &x)
    {
      std::int64_t v = 0;
      *this >> v;
      if (v < 0 && !std::is_signed_v<T>)
        fail("a count");
      x = static_cast<T>(v);
      return *this;
    }
    std::string token()
    {
      while (at_ < text_.size() && (text_[at_] == ' ' || text_[at_] == '\n'))
        ++at_;
      const std::size_t begin = at_;
      while (at_ < text_.size() && text_[at_] != ' ' && text_[at_] != '\n')
        ++at_;
      if (begin == at_)
        fail("more");
      std::string t = text_.substr(begin, at_ - begin);
      if (at_ < text_.size())
        ++at_; // the separator
      return t;
    }

    std::string text_, source_;
    std::size_t at_ = 0;
  };

  /// The state file `file` read, its first token checked to be `tag` (a
  /// std::runtime_error naming the file otherwise); reads go on after it.
  inline StateIn open_state(const std::string &file, const std::string &tag)
  {
    std::ifstream      f(file, std::ios::binary);
    std::ostringstream text;
    text << f.rdbuf();
    StateIn     in(text.str(), file);
    std::string first;
    in >> first;
    if (first != tag)
      in.fail("the tag " + tag);
    return in;
  }

  /// Plane vectors as the list x0, y0, x1, y1, ... of a state file, and back.
  inline std::vector<double> flat(const std::vector<dem::Vector<2>> &v)
  {
    std::vector<double> f;
    for (const auto &x : v)
      f.insert(f.end(), {x[0], x[1]});
    return f;
  }
  inline std::vector<dem::Vector<2>> vectors(const std::vector<double> &f)
  {
    std::vector<dem::Vector<2>> v;
    for (std::size_t k = 0; k + 1 < f.size(); k += 2)
      v.emplace_back(f[k], f[k + 1]);
    return v;
  }

  /// An energy account as the ten numbers of a state file, and back.
  inline std::vector<double> energies(const dem::EnergyAccount &e)
  {
    return {e.kinetic,   e.strain,    e.slip,        e.dashpot,       e.damping,
            e.body_work, e.wall_work, e.bond_strain, e.bond_breakage, e.external_work};
  }
  inline dem::EnergyAccount energy_account(const std::vector<double> &e, const StateIn &in)
  {
    if (e.size() != 10)
      in.fail("ten energies");
    return {e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8], e[9]};
  }
} // namespace studies
