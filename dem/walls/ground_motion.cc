#include <dem/walls/ground_motion.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dem
{
  namespace
  {
    /// The comma-separated cells of a line, blanks trimmed.
    std::vector<std::string> cells_of(const std::string &line)
    {
      std::vector<std::string> cells;
      std::stringstream        s(line);
      std::string              cell;
      while (std::getline(s, cell, ','))
        {
          const auto first = cell.find_first_not_of(" \t\r");
          const auto last  = cell.find_last_not_of(" \t\r");
          cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
        }
      return cells;
    }

    /// The cell as a finite number, or false.
    bool number_of(const std::string &cell, double &value)
    {
      if (cell.empty())
        return false;
      std::size_t used = 0;
      try
        {
          value = std::stod(cell, &used);
        }
      catch (const std::exception &)
        {
          return false;
        }
      return used == cell.size() && std::isfinite(value);
    }
  } // namespace

  AccelerationRecord read_acceleration_record(const std::string &file, const std::string &unit,
                                              const std::string &column)
  {
    if (unit != "g" && unit != "m/s^2")
      throw std::invalid_argument("acceleration record " + file + ": unit must be g or m/s^2, got '" + unit +
                                  "'");
    const double  factor = unit == "g" ? standard_gravity : 1.0;
    std::ifstream in(file);
    if (!in)
      throw std::runtime_error("acceleration record '" + file + "' cannot be read");
    AccelerationRecord record;
    std::string        line;
    std::size_t        number = 0, used = column.empty() ? 1 : 0;
    bool               first = true;
    auto               fail  = [&](const std::string &what) {
      throw std::runtime_error(file + ", line " + std::to_string(number) + ": " + what + " (line '" + line +
                                              "')");
    };
    while (std::getline(in, line))
      {
        ++number;
        const auto start = line.find_first_not_of(" \t\r");
        if (start == std::string::npos || line[start] == '#')
          continue;
        const auto cells = cells_of(line);
        double     t = 0, a = 0;
        if (first)
          {
            // A header names the columns: none of its cells is a number.
            first            = false;
            const bool names = std::none_of(cells.begin(), cells.end(), [](const std::string &c) {
              double x;
              return number_of(c, x);
            });
            if (!column.empty())
              {
                const auto it = std::find(cells.begin(), cells.end(), column);
                if (!names || it == cells.end())
                  fail("no column named '" + column + "' in the header");
                if (it == cells.begin())
                  fail("'" + column + "' is the time column (the first), not an acceleration");
                used = static_cast<std::size_t>(it - cells.begin());
              }
            if (names)
              continue;
          }
        if (cells.size() <= used)
          fail("expected " + std::to_string(used + 1) + " cells (time first), got " +
               std::to_string(cells.size()));
        if (!number_of(cells[0], t))
          fail("the time '" + cells[0] + "' is not a finite number");
        if (!number_of(cells[used], a))
          fail("the acceleration '" + cells[used] + "' is not a finite number");
        if (!record.time.empty() && !(t > record.time.back()))
          fail("the time " + cells[0] + " does not increase");
        record.time.push_back(t);
        record.acceleration.push_back(a * factor);
      }
    if (record.time.size() < 2)
      throw std::runtime_error(file + ": expected at least two samples (time, acceleration), found " +
                               std::to_string(record.time.size()));
    return record;
  }

  AccelerationRecord sine_sweep(const double f0, const double f1, const double duration,
                                const int samples_per_period)
  {
    for (const double x : {f0, f1, duration})
      if (!(x > 0) || !std::isfinite(x))
        throw std::invalid_argument("sine sweep: the frequencies and the duration must be > 0 and finite");
    if (samples_per_period < 4)
      throw std::invalid_argument("sine sweep: at least 4 samples per period");
    const double      f_max = std::max(f0, f1);
    const std::size_t n     = static_cast<std::size_t>(std::ceil(duration * f_max * samples_per_period));
    if (n > 100000000)
      throw std::invalid_argument("sine sweep: more than 1e8 samples (duration x frequency too large)");
    AccelerationRecord record;
    for (std::size_t k = 0; k <= n; ++k)
      {
        const double t = duration * static_cast<double>(k) / static_cast<double>(n);
        record.time.push_back(t);
        record.acceleration.push_back(std::sin(2 * M_PI * (f0 * t + (f1 - f0) * t * t / (2 * duration))));
      }
    return record;
  }

  GroundMotion::GroundMotion(const AccelerationRecord &record, const double peak, const Baseline baseline)
      : time_(record.time), acceleration_(record.acceleration)
  {
    if (time_.size() < 2 || time_.size() != acceleration_.size())
      throw std::invalid_argument(
          "ground motion: needs at least two samples, as many times as accelerations");
    for (std::size_t k = 1; k < time_.size(); ++k)
      if (!(time_[k] > time_[k - 1]))
        throw std::invalid_argument("ground motion: times must increase (sample " + std::to_string(k + 1) +
                                    ")");
    if (!(peak >= 0) || !std::isfinite(peak))
      throw std::invalid_argument("ground motion: the peak acceleration must be finite and >= 0");
    double recorded = 0;
    for (const double a : acceleration_)
      recorded = std::max(recorded, std::abs(a));
    if (peak > 0 && recorded == 0)
      throw std::invalid_argument("ground motion: a record of zeros cannot be scaled to a peak");
    scale_ = peak > 0 ? peak / recorded : 1.0;
    for (double &a : acceleration_)
      a *= scale_;
    peak_ = scale_ * recorded;

    integrate();
    const double t0 = time_.front(), T = time_.back() - t0;
    uncorrected_end_velocity_     = velocity_.back();
    uncorrected_end_displacement_ = displacement_.back();
    if (baseline == Baseline::linear)
      {
        // v(T) = V - c0 T - c1 T^2 / 2 = 0 and u(T) = U - c0 T^2 / 2 - c1 T^3 / 6 = 0.
        const double V = uncorrected_end_velocity_, U = uncorrected_end_displacement_;
        c1_ = (6 * V * T - 12 * U) / (T * T * T);
        c0_ = (V - c1_ * T * T / 2) / T;
        for (std::size_t k = 0; k < time_.size(); ++k)
          acceleration_[k] -= c0_ + c1_ * (time_[k] - t0);
        integrate();
      }
  }

  void GroundMotion::integrate()
  {
    // Exact integrals of the acceleration, linear over each interval of length h.
    velocity_.assign(time_.size(), 0.0);
    displacement_.assign(time_.size(), 0.0);
    for (std::size_t k = 0; k + 1 < time_.size(); ++k)
      {
        const double h = time_[k + 1] - time_[k], a0 = acceleration_[k], a1 = acceleration_[k + 1];
        velocity_[k + 1]     = velocity_[k] + h * (a0 + a1) / 2;
        displacement_[k + 1] = displacement_[k] + h * velocity_[k] + h * h * (2 * a0 + a1) / 6;
      }
  }

  double GroundMotion::correction_peak() const
  {
    return std::max(std::abs(c0_), std::abs(c0_ + c1_ * (time_.back() - time_.front())));
  }

  std::ptrdiff_t GroundMotion::interval(const double t, double &tau) const
  {
    if (!(t >= time_.front()) || t > time_.back())
      return -1;
    const auto     it = std::upper_bound(time_.begin(), time_.end(), t);
    std::ptrdiff_t k  = (it - time_.begin()) - 1;
    k                 = std::min<std::ptrdiff_t>(k, static_cast<std::ptrdiff_t>(time_.size()) - 2);
    tau               = t - time_[static_cast<std::size_t>(k)];
    return k;
  }

  double GroundMotion::acceleration(const double t) const
  {
    double     tau = 0;
    const auto k   = interval(t, tau);
    if (k < 0)
      return 0;
    const auto   j = static_cast<std::size_t>(k);
    const double h = time_[j + 1] - time_[j];
    return acceleration_[j] + (acceleration_[j + 1] - acceleration_[j]) * tau / h;
  }

  double GroundMotion::velocity(const double t) const
  {
    double     tau = 0;
    const auto k   = interval(t, tau);
    if (k < 0)
      return t > time_.back() ? velocity_.back() : 0;
    const auto   j = static_cast<std::size_t>(k);
    const double h = time_[j + 1] - time_[j], slope = (acceleration_[j + 1] - acceleration_[j]) / h;
    return velocity_[j] + acceleration_[j] * tau + slope * tau * tau / 2;
  }

  double GroundMotion::displacement(const double t) const
  {
    double     tau = 0;
    const auto k   = interval(t, tau);
    if (k < 0)
      return t > time_.back() ? displacement_.back() + velocity_.back() * (t - time_.back()) : 0;
    const auto   j = static_cast<std::size_t>(k);
    const double h = time_[j + 1] - time_[j], slope = (acceleration_[j + 1] - acceleration_[j]) / h;
    return displacement_[j] + velocity_[j] * tau + acceleration_[j] * tau * tau / 2 +
           slope * tau * tau * tau / 6;
  }
} // namespace dem
