#include <studies/common/json.h>
#include <studies/slope_sliding/slope_calibration.h>
#include <studies/study_runner.h>

#include <dem/io/atomic_file.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace studies::slope
{
  namespace
  {
    /// A deck's number: 15 digits give back the double of a decimal entry.
    std::string number(const double x)
    {
      std::ostringstream s;
      s.precision(15);
      s << x;
      return s.str();
    }

    std::string row_folder(const std::string &folder, const std::size_t k)
    {
      return (std::filesystem::path(folder) / ("row_" + std::to_string(k + 1))).string();
    }

    /// The biaxial deck of row k: the soil at `friction`, its rolling
    /// friction scaled by friction / the soil's (as the strength reduction
    /// scales both).
    std::string biaxial_deck(const std::string &out, const std::string &contact_law,
                             const double local_damping, const dem::Material &soil, const double friction,
                             const CalibrationSettings &s)
    {
      const double       scale = soil.friction > 0 ? friction / soil.friction : 1;
      std::ostringstream d;
      d << "# A biaxial test of the slope's soil for its calibration, written by the slope study.\n"
        << "set study     = biaxial\nset dimension = 2\nset materials = soil, platen\n"
        << "subsection simulation\n  set contact law   = " << contact_law << "\n  set gravity       = 0, 0\n"
        << "  set local damping = " << number(local_damping) << "\nend\n"
        << "subsection material soil\n  set density  = " << number(soil.density)
        << "\n  set friction = " << number(friction) << "\n";
      for (const auto &[name, value] : soil.contact.values())
        d << "  set " << name << " = " << number(name == "rolling friction" ? scale * value : value) << "\n";
      d << "end\n# Frictionless platens and side walls of the soil's stiffness.\nsubsection material platen\n"
        << "  set friction = 0\n";
      for (const auto &[name, value] : soil.contact.values())
        d << "  set " << name << " = " << number(name == "rolling friction" ? 0.0 : value) << "\n";
      d << "end\nsubsection biaxial\n  set specimen width         = " << number(s.width)
        << "\n  set specimen height        = " << number(s.height)
        << "\n  set porosity               = " << number(s.porosity)
        << "\n  set minimum radius         = " << number(s.radii.minimum)
        << "\n  set maximum radius         = " << number(s.radii.maximum)
        << "\n  set seed                   = " << s.seed
        << "\n  set particle material      = soil\n  set wall material          = platen\n"
        << "  set confining pressures    = ";
      for (std::size_t k = 0; k < s.pressures.size(); ++k)
        d << (k ? ", " : "") << number(s.pressures[k]);
      d << "\n  set consolidation friction = 0\n  set shearing friction      = " << number(friction)
        << "\n  set axial strain rate      = " << number(s.axial_strain_rate)
        << "\n  set axial strain           = " << number(s.axial_strain)
        << "\n  set snapshots per test     = 0\n  set plots                  = false\n"
        << "  set output directory       = " << std::filesystem::absolute(out).string() << "\nend\n";
      return d.str();
    }

    /// The number of `key` in a summary.json.
    double summary_value(const std::string &json, const std::string &key, const std::string &file)
    {
      const std::regex re("\n  \"" + std::regex_replace(key, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)") +
                          "\": ([-+0-9.eE]+)");
      std::smatch      m;
      if (!std::regex_search(json, m, re))
        throw std::runtime_error("calibration: " + file + " has no value of '" + key + "' (a failed fit?)");
      try
        {
          return std::stod(m[1]);
        }
      catch (const std::exception &)
        {
          throw std::runtime_error("calibration: " + file + " has no number for '" + key + "'");
        }
    }
  } // namespace

  std::vector<CalibrationRow> calibrate(const std::string &folder, const std::string &contact_law,
                                        const double local_damping, const dem::Material &soil,
                                        const CalibrationSettings &s)
  {
    if (s.frictions.empty() || s.pressures.size() < 2)
      throw std::invalid_argument("calibration: needs a friction and at least two confining pressures");
    for (std::size_t k = 0; k < s.frictions.size(); ++k)
      {
        const std::string out = row_folder(folder, k);
        std::filesystem::create_directories(out);
        const std::string deck = out + "/biaxial.prm";
        dem::io::write_file_atomically(deck, biaxial_deck(out, contact_law, local_damping, soil,
                                                          s.frictions[k], s));
        std::cout << "calibration " << k + 1 << "/" << s.frictions.size() << ": contact friction "
                  << s.frictions[k] << " (" << deck << ")\n"
                  << std::flush;
        if (studies::run_deck(deck) != 0)
          throw std::runtime_error("calibration: the biaxial tests of " + deck + " failed");
      }
    return read_calibration(folder, s.frictions);
  }

  void declare_calibration_entries(Deck &deck, const std::string &height_of)
  {
    using dealii::Patterns::Double;
    const double inf = std::numeric_limits<double>::max();
    deck.declare(
        "calibration pressures", "", dealii::Patterns::List(Double(1e-3, inf)), "Pa",
        "Confining pressures of the biaxial tests, at least two (empty: a quarter, a half and one of "
        "the vertical stress at half " +
            height_of + ", rho g (1 - porosity) H / 2).");
    deck.declare("calibration width", "20", Double(4, 1000), "mean diameters",
                 "Width of the biaxial specimens (their height twice that).");
    deck.declare("calibration inertial number", "5e-4", Double(1e-7, 0.1), "-",
                 "Sets the tests' axial strain rate: I = rate d sqrt(rho / p) at the lowest pressure "
                 "(quasi-static below 1e-3).");
    deck.declare("calibration axial strain", "0.1", Double(1e-3, 0.5), "-", "Axial strain of each test.");
  }

  CalibrationSettings read_calibration_entries(const Deck &deck, const dem::RadiusDistribution &radii,
                                               const double diameter, const double porosity,
                                               const std::uint64_t seed, const double density,
                                               const double half)
  {
    CalibrationSettings s;
    s.pressures = deck.get_numbers("calibration pressures");
    if (s.pressures.empty())
      s.pressures = {0.25 * half, 0.5 * half, half};
    if (s.pressures.size() < 2)
      deck.fail("calibration pressures", "at least two pressures (a Mohr-Coulomb fit)");
    s.radii             = radii;
    s.width             = deck.get_double("calibration width") * diameter;
    s.height            = 2 * s.width;
    s.porosity          = porosity;
    s.seed              = seed;
    s.axial_strain      = deck.get_double("calibration axial strain");
    const double lowest = *std::min_element(s.pressures.begin(), s.pressures.end());
    s.axial_strain_rate = deck.get_double("calibration inertial number") /
                          (diameter * std::sqrt(density / lowest));
    return s;
  }

  std::string calibration_row_json(const CalibrationRow &r)
  {
    return "\"peak friction angle [deg]\": " + json_number(r.peak_angle) +
           ", \"peak cohesion [Pa]\": " + json_number(r.peak_cohesion) +
           ", \"critical state friction angle [deg]\": " + json_number(r.critical_angle) +
           ", \"critical state cohesion [Pa]\": " + json_number(r.critical_cohesion) +
           ", \"secant modulus E50 [Pa]\": " + json_number(r.e50) +
           ", \"poisson ratio\": " + json_number(r.poisson);
  }

  std::vector<CalibrationRow> read_calibration(const std::string         &folder,
                                               const std::vector<double> &frictions)
  {
    std::vector<CalibrationRow> table;
    for (std::size_t k = 0; k < frictions.size(); ++k)
      {
        const std::string file = row_folder(folder, k) + "/summary.json";
        // The row's deck was run at this friction (not one of an earlier list).
        {
          std::ifstream     deck(row_folder(folder, k) + "/biaxial.prm");
          const std::string text((std::istreambuf_iterator<char>(deck)), std::istreambuf_iterator<char>());
          if (text.find("set shearing friction      = " + number(frictions[k]) + "\n") == std::string::npos)
            throw std::runtime_error("calibration: " + row_folder(folder, k) +
                                     " holds no biaxial tests at the contact friction " +
                                     number(frictions[k]));
        }
        std::ifstream in(file);
        if (!in)
          throw std::runtime_error("calibration: no summary " + file);
        const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        CalibrationRow    r;
        r.friction          = frictions[k];
        r.peak_angle        = summary_value(json, "peak friction angle [deg]", file);
        r.peak_cohesion     = summary_value(json, "peak cohesion [Pa]", file);
        r.critical_angle    = summary_value(json, "critical state friction angle [deg]", file);
        r.critical_cohesion = summary_value(json, "critical state cohesion [Pa]", file);
        r.e50               = summary_value(json, "mean of the tests: secant modulus E50 [Pa]", file);
        r.poisson           = summary_value(json, "mean of the tests: poisson ratio", file);
        r.mean_peak_angle   = summary_value(json, "mean of the tests: peak friction angle [deg]", file);
        table.push_back(r);
      }
    return table;
  }

  double continuum_factor(const std::vector<CalibrationRow> &table, const double friction,
                          const double factor)
  {
    // phi(mu) through the rows, in order of friction.
    std::vector<std::pair<double, double>> curve;
    for (const auto &r : table)
      curve.push_back({r.friction, r.peak_angle});
    std::sort(curve.begin(), curve.end());
    auto phi = [&](const double mu) {
      if (curve.size() < 2 || mu < curve.front().first || mu > curve.back().first)
        return std::numeric_limits<double>::quiet_NaN();
      for (std::size_t k = 1; k < curve.size(); ++k)
        if (mu <= curve[k].first)
          {
            const auto &[a, pa] = curve[k - 1];
            const auto &[b, pb] = curve[k];
            return b > a ? pa + (pb - pa) * (mu - a) / (b - a) : pb;
          }
      return curve.back().second;
    };
    constexpr double degree = 3.14159265358979323846 / 180;
    return std::tan(phi(friction) * degree) / std::tan(phi(friction / factor) * degree);
  }
} // namespace studies::slope
