// Study decks: deal.II ParameterHandler files, with errors that name the file,
// the section, the key and what was expected.
#pragma once

#include <dem/core/dimension.h>
#include <dem/core/parameter_schema.h>

#include <deal.II/base/parameter_handler.h>

#include <cstdint>
#include <ostream>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace studies
{
  /// A deck that cannot be run; the message says where and what was expected.
  class DeckError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /**
   * A deck being read. Declarations are made with the `declare_*` helpers, which
   * put the unit into the documentation; values are read back with `get_*`,
   * which check what the patterns cannot (vector lengths, names of materials).
   *
   * Decks with named subsections (`subsection material sand`) are read in two
   * passes: the first learns the names from list entries, the second reads
   * everything.
   */
  class Deck
  {
  public:
    explicit Deck(std::string file_name) : file_(std::move(file_name)) {}

    dealii::ParameterHandler &prm() { return prm_; }
    const std::string        &file() const { return file_; }

    /// Parse the file; undefined entries are skipped in the first pass only.
    /// Includes are read relative to the including file's folder; a cycle of
    /// includes, a key given twice with two values in one file, a section opened
    /// twice in one file and bytes that are not text are errors naming the file
    /// and line. (A key from an included file may be set again by the deck that
    /// includes it: the later value holds.)
    void parse(bool skip_undefined);

    /// True if the parsed files open section `section` (a path such as
    /// "material sand" or "wall top / servo").
    bool has_section(const std::string &section) const;

    /// Declare an entry with its unit shown in the documentation.
    void declare(const std::string &name, const std::string &default_value,
                 const dealii::Patterns::PatternBase &pattern, const std::string &unit,
                 const std::string &description);

    /// Declare a dem::EntrySpec (a sub-model's own entry).
    void declare(const dem::EntrySpec &entry);

    /// Enter/leave a subsection; the path is remembered for error messages.
    void enter(const std::string &section);
    void leave();

    double      get_double(const std::string &name) const;
    long        get_integer(const std::string &name) const;
    bool        get_bool(const std::string &name) const;
    std::string get(const std::string &name) const;

    /// A comma-separated list of `dim` numbers.
    template <int dim>
    dem::Vector<dim> get_vector(const std::string &name) const;

    /// A list of numbers of any length (may be empty).
    std::vector<double> get_numbers(const std::string &name) const;

    /// Particle ids: comma-separated integers from 1 to 2^53 and ranges `a-b`
    /// ("1-100, 205, 300-310"), at most ten million in all, in the order given.
    std::vector<std::uint64_t> get_ids(const std::string &name) const;

    /// A list of names (comma separated, may be empty).
    std::vector<std::string> get_names(const std::string &name) const;

    /// The file that entry `name` names, relative to the deck's folder unless
    /// absolute; empty if the entry is.
    std::string get_path(const std::string &name) const;

    /// A list of points separated by ';', each of `dim` comma-separated numbers.
    template <int dim>
    std::vector<dem::Vector<dim>> get_points(const std::string &name) const;

    /// An error about entry `name` of the current section: "FILE, section S,
    /// key K: expected E, got 'value'".
    [[noreturn]] void fail(const std::string &name, const std::string &expected) const;

    /// True if entry `name` is declared in the section path `sections`.
    bool declares(const std::vector<std::string> &sections, const std::string &name) const;

    /// The current section path, e.g. "wall top".
    std::string section() const;

    /// Write every declared entry with its section, default, allowed values,
    /// unit and description (the deck reference of `demfem print-parameters`).
    void print_reference(std::ostream &out) const;

  private:
    /// The physical limit of entry `name` of the current section (0: none).
    double limit_of(const std::string &name) const;
    /// `value` if finite, normal and within the entry's physical limit; else fail().
    double checked(const std::string &name, double value, const std::string &expected) const;

    struct Declared
    {
      std::string section, name, default_value, allowed, unit, description;
    };

    /// A line of the deck with its includes expanded, and where it came from.
    struct Line
    {
      std::string   text, file;
      unsigned long line = 0;
      std::string   section; ///< "top level" or "section '...'"
    };

    void read_lines(const std::string &file, std::vector<std::string> &stack, const std::string &from);
    void check_lines();

    std::vector<Line>        lines_;
    std::set<std::string>    sections_;
    std::vector<Declared>    declared_;
    std::string              file_;
    dealii::ParameterHandler prm_;
    std::vector<std::string> path_;
    bool                     parsed_ = false;
  };

  /// The largest magnitude an entry of `unit` may take ("m": 1e6, "Pa": 1e13,
  /// ...; 0: no limit). Entries declared without an upper bound are declared
  /// with this one.
  double physical_limit(const std::string &unit);

  /// Split s at `separator`, trimming blanks; an empty string gives no item.
  std::vector<std::string> split(const std::string &s, char separator);
} // namespace studies
