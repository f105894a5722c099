#include <fem/time_series.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace fem
{
  TimeSeries::TimeSeries(std::vector<double> times, std::vector<double> values)
      : times_(std::move(times)), values_(std::move(values))
  {
    if (times_.size() != values_.size() || times_.size() < 2)
      throw std::invalid_argument("time series: needs at least two samples, as many times as values");
    for (std::size_t k = 1; k < times_.size(); ++k)
      if (!(times_[k] > times_[k - 1]))
        throw std::invalid_argument("time series: times must increase (sample " + std::to_string(k + 1) +
                                    ")");
  }

  TimeSeries TimeSeries::read_csv(const std::string &file)
  {
    std::ifstream in(file);
    if (!in)
      throw std::invalid_argument("input motion file '" + file + "' cannot be read");
    std::vector<double> t, v;
    std::string         line;
    std::size_t         number = 0;
    bool                header = true;
    while (std::getline(in, line))
      {
        ++number;
        if (line.empty() || line[0] == '#')
          continue;
        std::replace(line.begin(), line.end(), ',', ' ');
        std::istringstream s(line);
        double             a, b;
        if (!(s >> a >> b) || !std::isfinite(a) || !std::isfinite(b))
          {
            if (header && t.empty())
              {
                header = false;
                continue;
              }
            throw std::invalid_argument(file + ", line " + std::to_string(number) +
                                        ": expected two numbers 'time, value', got '" + line + "'");
          }
        header = false;
        if (!t.empty() && !(a > t.back()))
          throw std::invalid_argument(file + ", line " + std::to_string(number) + ": time " +
                                      std::to_string(a) + " does not increase");
        t.push_back(a);
        v.push_back(b);
      }
    if (t.size() < 2)
      throw std::invalid_argument(file + ": expected at least two samples 'time, value'");
    return TimeSeries(t, v);
  }

  double TimeSeries::operator()(double t) const
  {
    if (times_.empty() || t < times_.front() || t > times_.back())
      return 0;
    const auto it = std::upper_bound(times_.begin(), times_.end(), t);
    if (it == times_.end())
      return values_.back();
    const std::size_t k = static_cast<std::size_t>(it - times_.begin());
    const double      w = (t - times_[k - 1]) / (times_[k] - times_[k - 1]);
    return (1 - w) * values_[k - 1] + w * values_[k];
  }
} // namespace fem
