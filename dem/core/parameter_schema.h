// Deck entries declared by the DEM core without depending on a deck library.
//
// A sub-model (a contact law, a damping model) lists its entries here; the deck
// layer in studies/ turns each into a deal.II ParameterHandler entry, and
// `demfem print-parameters` documents them. dem/ itself never parses text decks.
#pragma once

#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace dem
{
  /// One declared entry: name (lowercase with spaces), default, allowed values,
  /// unit and description.
  struct EntrySpec
  {
    enum class Kind
    {
      real,      ///< a double in [minimum, maximum]
      integer,   ///< an integer in [minimum, maximum]
      boolean,   ///< true/false
      selection, ///< one of `choices` (separated by '|')
      text       ///< any string
    };

    std::string name;
    std::string default_value;
    Kind        kind    = Kind::real;
    double      minimum = -std::numeric_limits<double>::max();
    double      maximum = std::numeric_limits<double>::max();
    std::string choices;
    std::string unit;
    std::string description;
  };

  /// Helper to declare a real entry.
  inline EntrySpec real_entry(std::string name, std::string default_value, double minimum, double maximum,
                              std::string unit, std::string description)
  {
    EntrySpec e;
    e.name          = std::move(name);
    e.default_value = std::move(default_value);
    e.kind          = EntrySpec::Kind::real;
    e.minimum       = minimum;
    e.maximum       = maximum;
    e.unit          = std::move(unit);
    e.description   = std::move(description);
    return e;
  }

  /// Parsed values of a list of entries, by entry name.
  class ParameterValues
  {
  public:
    void set(const std::string &name, const double value) { values_[name] = value; }

    bool has(const std::string &name) const { return values_.count(name) != 0; }

    /// The value of `name`; throws std::out_of_range naming the missing entry.
    double get(const std::string &name) const
    {
      const auto it = values_.find(name);
      if (it == values_.end())
        throw std::out_of_range("parameter '" + name + "' was not given");
      return it->second;
    }

    /// Every value by name.
    const std::map<std::string, double> &values() const { return values_; }

    /// Fill every declared real entry that is not set with its default.
    void fill_defaults(const std::vector<EntrySpec> &entries)
    {
      for (const auto &e : entries)
        if (e.kind == EntrySpec::Kind::real && !has(e.name))
          set(e.name, std::stod(e.default_value));
    }

  private:
    std::map<std::string, double> values_;
  };
} // namespace dem
