// A history read from a CSV file (time, value), linearly interpolated.
#pragma once

#include <string>
#include <vector>

namespace fem
{
  class TimeSeries
  {
  public:
    TimeSeries() = default;
    TimeSeries(std::vector<double> times, std::vector<double> values);

    /// Read `file`: two columns, time [s] and value, comma separated; lines
    /// starting with '#' and one header line are skipped. Errors name the
    /// file and the line.
    static TimeSeries read_csv(const std::string &file);

    /// The value at time t: linear between samples, 0 before the first and
    /// after the last (a record that has ended).
    double                     operator()(double t) const;
    double                     end_time() const { return times_.empty() ? 0 : times_.back(); }
    const std::vector<double> &times() const { return times_; }
    const std::vector<double> &values() const { return values_; }

  private:
    std::vector<double> times_, values_;
  };
} // namespace fem
