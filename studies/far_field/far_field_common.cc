#include <dem/io/atomic_file.h>
#include <studies/far_field/far_field_common.h>

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <sstream>

namespace studies::far_field
{
  using namespace dealii;
  using Patterns::Bool;
  using Patterns::Double;
  using Patterns::Selection;

  void ensure_mpi()
  {
    static std::unique_ptr<Utilities::MPI::MPI_InitFinalize> mpi;
    int                                                      started = 0;
    MPI_Initialized(&started);
    if (started)
      return;
    static int    argc     = 1;
    static char   name[]   = "demfem";
    static char  *values[] = {name, nullptr};
    static char **argv     = values;
    mpi                    = std::make_unique<Utilities::MPI::MPI_InitFinalize>(argc, argv, 1);
  }

  bool root() { return Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0; }

  void declare_zone(Deck &deck, const std::string &name, const std::string &e, const std::string &nu,
                    const std::string &density, const std::string &model, const std::string &c,
                    const std::string &phi, const std::string &psi)
  {
    deck.enter(name);
    deck.declare("young's modulus", e, Double(1e-9, max_double), "Pa", "Young's modulus E.");
    deck.declare("poisson's ratio", nu, Double(-0.999, 0.4999), "-", "Poisson's ratio nu.");
    deck.declare("density", density, Double(1e-9, max_double), "kg/m^3", "Mass density.");
    deck.declare("model", model, Selection("elastic|mohr-coulomb"), "",
                 "Linear elastic, or Mohr-Coulomb perfect plasticity with non-associated flow.");
    deck.declare("cohesion", c, Double(0, max_double), "Pa", "Mohr-Coulomb cohesion c.");
    deck.declare("friction angle", phi, Double(0, 89), "deg", "Mohr-Coulomb friction angle phi.");
    deck.declare("dilation angle", psi, Double(0, 89), "deg", "Dilation angle psi (at most phi).");
    deck.declare("tensile strength", "-1", Double(-1, max_double), "Pa",
                 "Tension cutoff; -1: none (the apex c cot(phi)).");
    deck.leave();
  }

  fem::Zone read_zone(Deck &deck, const std::string &name)
  {
    deck.enter(name);
    fem::Zone z;
    z.name             = name;
    z.youngs_modulus   = deck.get_double("young's modulus");
    z.poisson_ratio    = deck.get_double("poisson's ratio");
    z.density          = deck.get_double("density");
    z.plastic          = deck.get("model") == "mohr-coulomb";
    z.cohesion         = deck.get_double("cohesion");
    z.friction_angle   = deck.get_double("friction angle");
    z.dilation_angle   = deck.get_double("dilation angle");
    z.tensile_strength = deck.get_double("tensile strength");
    if (z.dilation_angle > z.friction_angle)
      deck.fail("dilation angle",
                "at most the friction angle (" + std::to_string(z.friction_angle) + " deg)");
    if (z.plastic && z.cohesion == 0 && z.friction_angle == 0)
      deck.fail("cohesion", "> 0 where the friction angle is 0 (a material with no strength)");
    deck.leave();
    return z;
  }

  void declare_output(Deck &deck, const std::string &study)
  {
    std::string folder = study;
    std::replace(folder.begin(), folder.end(), ' ', '_');
    deck.declare("output directory", "results/" + folder, Patterns::Anything(), "",
                 "Folder for history.csv, summary.json, the fields (.pvtu/.pvd) and plots/.");
    deck.declare("plots", "true", Bool(), "", "Draw the figures into plots/ (python3-matplotlib).");
  }

  std::string output_folder(Deck &deck)
  {
    const std::string out = deck.get("output directory");
    if (out.empty())
      deck.fail("output directory", "a folder name");
    if (root())
      std::filesystem::create_directories(deck.get_bool("plots") ? out + "/plots" : out);
    MPI_Barrier(MPI_COMM_WORLD);
    return out;
  }

  void write_pvd(const std::string &out, const std::vector<std::pair<double, std::string>> &files)
  {
    if (!root())
      return;
    std::vector<std::pair<double, std::vector<std::string>>> steps;
    for (const auto &[t, f] : files)
      steps.push_back({t, {f}});
    write_pvd_parts(out + "/fields.pvd", steps);
  }

  void write_pvd_parts(const std::string                                              &path,
                       const std::vector<std::pair<double, std::vector<std::string>>> &steps)
  {
    std::ostringstream s;
    s << std::setprecision(12)
      << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
    for (const auto &[t, files] : steps)
      for (std::size_t part = 0; part < files.size(); ++part)
        s << "    <DataSet timestep=\"" << t << "\" group=\"\" part=\"" << part << "\" file=\"" << files[part]
          << "\"/>\n";
    s << "  </Collection>\n</VTKFile>\n";
    dem::io::write_file_atomically(path, s.str());
  }

  double seconds_since(std::chrono::steady_clock::time_point start)
  {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  void declare_input_motion(Deck &deck)
  {
    deck.declare("input motion", "pulse", Selection("pulse|file"), "",
                 "pulse: a Gaussian velocity pulse; file: a record read from 'input file'.");
    deck.declare("pulse width", "0.05", Double(1e-6, max_double), "s", "Width of the Gaussian pulse.");
    deck.declare("pulse peak velocity", "1", Double(1e-12, max_double), "m/s",
                 "Peak velocity of the Gaussian pulse.");
    deck.declare("input file", "", Patterns::Anything(), "",
                 "CSV file of the record: time [s], value (velocity [m/s] or acceleration [m/s^2]).");
    deck.declare("input quantity", "velocity", Selection("velocity|acceleration"), "",
                 "What the record holds (an acceleration is integrated to a velocity).");
    deck.declare("input is", "outcrop", Selection("outcrop|incident"), "",
                 "outcrop: the record is the motion of rock outcrop (twice the incident wave); "
                 "incident: it is the upgoing wave itself.");
  }

  void declare_rock(Deck &deck, const std::string &shear_wave_speed)
  {
    deck.declare("rock shear wave speed", shear_wave_speed, Double(1e-6, max_double), "m/s",
                 "Shear wave speed of the elastic rock under the ground (the compliant base).");
    deck.declare("rock density", "2400", Double(1e-6, max_double), "kg/m^3", "Density of the rock.");
  }

  InputMotion read_input_motion(Deck &deck)
  {
    fem::TimeSeries record;
    if (deck.get("input motion") == "file")
      {
        const std::string file = deck.get("input file");
        if (file.empty())
          deck.fail("input file", "a CSV file (time, value) when 'input motion' is file");
        try
          {
            record = fem::TimeSeries::read_csv(file);
          }
        catch (const std::exception &e)
          {
            deck.fail("input file", std::string("a readable record (") + e.what() + ")");
          }
        if (deck.get("input quantity") == "acceleration")
          {
            std::vector<double> v(record.times().size(), 0.0);
            for (std::size_t k = 1; k < v.size(); ++k)
              v[k] = v[k - 1] + 0.5 * (record.values()[k] + record.values()[k - 1]) *
                                    (record.times()[k] - record.times()[k - 1]);
            record = fem::TimeSeries(record.times(), v);
          }
      }
    else
      {
        const double        width = deck.get_double("pulse width"), delay = 6 * width;
        const double        peak = deck.get_double("pulse peak velocity");
        std::vector<double> t, v;
        for (double s = 0; s <= 12 * width; s += width / 50)
          {
            t.push_back(s);
            v.push_back(peak * std::exp(-std::pow((s - delay) / width, 2)));
          }
        record = fem::TimeSeries(t, v);
      }
    return {record, deck.get("input is") == "outcrop" ? 0.5 : 1.0};
  }

  double amplification(const std::vector<double> &times, const std::vector<double> &response,
                       const std::function<double(double)> &incident, const double f)
  {
    std::complex<double> s_out = 0, s_in = 0;
    for (std::size_t k = 0; k < times.size(); ++k)
      {
        const std::complex<double> phase = std::exp(std::complex<double>(0, -2 * M_PI * f * times[k]));
        s_out += response[k] * phase;
        s_in += incident(times[k]) * phase;
      }
    return std::abs(s_out / s_in);
  }

  double InputMotion::amplification(const std::vector<double> &times, const std::vector<double> &response,
                                    double f) const
  {
    return far_field::amplification(
        times, response, [this](const double t) { return incident(t); }, f);
  }

  std::string gather_rows(const std::string &header, const std::string &rows)
  {
    const std::vector<std::string> parts = Utilities::MPI::gather(MPI_COMM_WORLD, rows, 0);
    std::string                    all   = header;
    for (const auto &part : parts)
      all += part;
    return root() ? all : std::string();
  }
} // namespace studies::far_field
