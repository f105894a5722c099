#include <studies/calibration/calibration.h>
#include <studies/common/json.h>
#include <studies/common/plot_script.h>
#include <studies/common/processes.h>
#include <studies/common/progress.h>
#include <studies/deck/deck.h>
#include <studies/study_runner.h>

#include <dem/io/atomic_file.h>

#include <mpi.h>
#include <nlopt.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

extern char **environ;

namespace studies::calibration
{
  namespace fs = std::filesystem;

  namespace
  {
    /// All digits of a double, for decks and for comparing points.
    std::string digits(const double x)
    {
      std::ostringstream s;
      s.precision(17);
      s << x;
      return s.str();
    }

    /// The number of top-level key `key` of a summary.json; NaN for null,
    /// `found` false where the key is not there.
    double summary_number(const std::string &json, const std::string &key, bool &found)
    {
      return json_number_after(json, "\n  " + json_string(key) + ": ", found);
    }

    /// Set `sections`/`key` to `value` in a parsed deck; false if the
    /// entry's pattern refuses it.
    bool accepts(dealii::ParameterHandler &prm, const std::vector<std::string> &sections,
                 const std::string &key, const std::string &value)
    {
      for (const auto &s : sections)
        prm.enter_subsection(s);
      bool ok = true;
      try
        {
          prm.set(key, value);
        }
      catch (const dealii::ExceptionBase &)
        {
          ok = false;
        }
      for (std::size_t k = 0; k < sections.size(); ++k)
        prm.leave_subsection();
      return ok;
    }

    /// 'a/b/key' as sections {a, b} and key.
    std::pair<std::vector<std::string>, std::string> entry_path(const std::string &entry)
    {
      auto path = split(entry, '/');
      if (path.size() < 2 || path.back().empty())
        return {{}, ""};
      const std::string key = path.back();
      path.pop_back();
      return {path, key};
    }

    void declare_top(Deck &deck)
    {
      using namespace dealii::Patterns;
      deck.enter("calibration");
      deck.declare("lab tests", "", List(Anything()), "-",
                   "Names of the lab tests, each with a section 'lab test NAME' naming its deck.");
      deck.declare("parameters", "", List(Anything()), "-",
                   "Names of the free micro-parameters, each with a section 'parameter NAME'.");
      deck.declare("targets", "", List(Anything()), "-",
                   "Names of the targets, each with a section 'target NAME'.");
      deck.declare("seeds", "1, 2, 3", List(Integer(1)), "-",
                   "Specimen seeds: every point runs every lab test on each (the mean and its standard "
                   "error enter the misfit).");
      deck.declare("budget", "60", Integer(1), "runs",
                   "The most lab-test runs in all (one deck on one seed is one run), the design's "
                   "included.");
      deck.declare("initial points", "0", Integer(0), "-",
                   "Points of the Latin hypercube design run first (0: twice the parameters plus "
                   "one); they give the sensitivities, and the search starts from the best of them "
                   "and the start values.");
      deck.declare("design seed", "1", Integer(0), "-", "Seed of the Latin hypercube.");
      deck.declare("processes", "0", Integer(0, 256), "-",
                   "Lab-test runs at a time, each its own process (0: one per core).");
      deck.declare("step tolerance", "1e-3", Double(1e-8, 0.5), "-",
                   "The search stops when its steps are below this share of every parameter's range.");
      deck.declare("model steps", "1", Integer(0), "-",
                   "Model points after the design (0: none): each where linear fits over the points so far "
                   "meet the targets best, within a trust radius of the best point; a model point that "
                   "did not improve the best sets the radius to half its step's length.");
      deck.declare("model radius", "2", Double(1e-3, 2), "-",
                   "The first model step's trust radius, in the parameters normalised to [0, 1] "
                   "(Euclidean; 2: no limit).");
      deck.declare("output directory", "results/calibration", Anything(), "-",
                   "Where the points, calibration.csv, summary.json and calibrated.prm go.");
      deck.leave();
    }
  } // namespace

  double to_unit(const Parameter &p, const double value)
  {
    return p.log ? std::log(value / p.lower) / std::log(p.upper / p.lower)
                 : (value - p.lower) / (p.upper - p.lower);
  }

  std::vector<double> entry_values(const std::vector<Parameter> &parameters, const std::vector<double> &x)
  {
    std::vector<double> v(x);
    for (std::size_t k = 0; k < parameters.size() && k < x.size(); ++k)
      if (parameters[k].times_index < x.size())
        v[k] = x[k] * x[parameters[k].times_index];
    return v;
  }

  double from_unit(const Parameter &p, const double u)
  {
    const double c = std::clamp(u, 0.0, 1.0);
    return p.log ? p.lower * std::pow(p.upper / p.lower, c) : p.lower + c * (p.upper - p.lower);
  }

  std::vector<std::vector<double>> latin_hypercube(const std::size_t n, const std::size_t dim,
                                                   const std::uint64_t seed)
  {
    std::vector<std::vector<double>> u(n, std::vector<double>(dim));
    std::mt19937_64                  rng(seed);
    for (std::size_t d = 0; d < dim; ++d)
      {
        std::vector<std::size_t> strata(n);
        std::iota(strata.begin(), strata.end(), 0);
        // Fisher-Yates with the generator's raw numbers: the same on every library.
        for (std::size_t k = n; k > 1; --k)
          std::swap(strata[k - 1], strata[rng() % k]);
        for (std::size_t k = 0; k < n; ++k)
          u[k][d] = (strata[k] + 0.5) / n;
      }
    return u;
  }

  Result summarise(const std::vector<double> &values)
  {
    Result r;
    double sum = 0;
    for (const double v : values)
      if (std::isfinite(v))
        {
          sum += v;
          ++r.seeds;
        }
    if (r.seeds == 0)
      {
        r.mean = std::numeric_limits<double>::quiet_NaN();
        return r;
      }
    r.mean = sum / r.seeds;
    if (r.seeds > 1)
      {
        double squares = 0;
        for (const double v : values)
          if (std::isfinite(v))
            squares += (v - r.mean) * (v - r.mean);
        r.standard_error = std::sqrt(squares / (r.seeds - 1) / r.seeds);
      }
    return r;
  }

  double band(const Target &t) { return t.absolute > 0 ? t.absolute : t.tolerance * std::abs(t.value); }

  double residual(const Target &t, const Result &r) { return (r.mean - t.value) / band(t); }

  double misfit(const std::vector<Target> &targets, const std::vector<Result> &results)
  {
    double m = 0;
    for (std::size_t k = 0; k < targets.size(); ++k)
      {
        // The expected square of the mean's distance to the value: its bias
        // squared plus its variance, in bands (scatter is not rewarded).
        const double r = residual(targets[k], results[k]), e = results[k].standard_error / band(targets[k]);
        m += std::isfinite(r) ? targets[k].weight * (r * r + e * e) : 1e6;
      }
    return m;
  }

  bool met(const Target &t, const Result &r)
  {
    return std::isfinite(r.mean) && std::abs(r.mean - t.value) <= band(t);
  }

  namespace
  {
    /// Solve A x = b (n x n, partial pivoting); false if singular.
    bool solve(std::vector<std::vector<double>> A, std::vector<double> &b)
    {
      const std::size_t m = b.size();
      for (std::size_t c = 0; c < m; ++c)
        {
          std::size_t pivot = c;
          for (std::size_t r = c + 1; r < m; ++r)
            if (std::abs(A[r][c]) > std::abs(A[pivot][c]))
              pivot = r;
          if (!(std::abs(A[pivot][c]) > 1e-300))
            return false;
          std::swap(A[c], A[pivot]);
          std::swap(b[c], b[pivot]);
          for (std::size_t r = 0; r < m; ++r)
            if (r != c)
              {
                const double f = A[r][c] / A[c][c];
                for (std::size_t k = c; k < m; ++k)
                  A[r][k] -= f * A[c][k];
                b[r] -= f * b[c];
              }
        }
      for (std::size_t c = 0; c < m; ++c)
        b[c] /= A[c][c];
      return true;
    }

    /// Least squares y = a + sum b_j u_j over the points with a finite y:
    /// {a, b_1, ..., b_dim}, or empty with fewer than dim + 1 such points or
    /// a singular design.
    std::vector<double> linear_fit(const std::vector<std::vector<double>> &u, const std::vector<double> &y)
    {
      const std::size_t                dim = u.empty() ? 0 : u.front().size(), m = dim + 1;
      std::vector<std::vector<double>> A(m, std::vector<double>(m, 0.0));
      std::vector<double>              rhs(m, 0.0);
      std::size_t                      count = 0;
      for (std::size_t p = 0; p < u.size(); ++p)
        {
          if (!std::isfinite(y[p]))
            continue;
          ++count;
          std::vector<double> row(m, 1.0);
          for (std::size_t j = 0; j < dim; ++j)
            row[j + 1] = u[p][j];
          for (std::size_t i = 0; i < m; ++i)
            {
              for (std::size_t j = 0; j < m; ++j)
                A[i][j] += row[i] * row[j];
              rhs[i] += row[i] * y[p];
            }
        }
      if (count < m)
        return {};
      // Scaled to the largest diagonal, a design with no spread is singular.
      double scale = 0;
      for (std::size_t i = 0; i < m; ++i)
        scale = std::max(scale, A[i][i]);
      for (std::size_t i = 0; i < m; ++i)
        if (!(A[i][i] > 1e-12 * scale))
          return {};
      if (!solve(A, rhs))
        return {};
      return rhs;
    }
  } // namespace

  std::vector<std::vector<double>> sensitivities(const std::vector<std::vector<double>> &u,
                                                 const std::vector<std::vector<double>> &y,
                                                 const std::vector<Target>              &targets)
  {
    const std::size_t                dim = u.empty() ? 0 : u.front().size();
    std::vector<std::vector<double>> s(targets.size(),
                                       std::vector<double>(dim, std::numeric_limits<double>::quiet_NaN()));
    for (std::size_t t = 0; t < targets.size(); ++t)
      {
        std::vector<double> v;
        for (const auto &row : y)
          v.push_back(row[t] / band(targets[t]));
        const auto fit = linear_fit(u, v);
        if (!fit.empty())
          for (std::size_t j = 0; j < dim; ++j)
            s[t][j] = fit[j + 1];
      }
    return s;
  }

  std::vector<double> model_point(const std::vector<std::vector<double>> &u,
                                  const std::vector<std::vector<double>> &y,
                                  const std::vector<Target> &targets, const std::vector<double> &anchor,
                                  const double radius)
  {
    const std::size_t                dim = anchor.size();
    std::vector<std::vector<double>> M(dim, std::vector<double>(dim, 0.0));
    std::vector<double>              rhs(dim, 0.0);
    bool                             any = false;
    for (std::size_t t = 0; t < targets.size(); ++t)
      {
        // ln|y| where every result and the value share a sign (moduli and
        // strengths grow by factors), y itself otherwise.
        bool positive = targets[t].value > 0, negative = targets[t].value < 0;
        for (const auto &row : y)
          if (std::isfinite(row[t]))
            {
              positive = positive && row[t] > 0;
              negative = negative && row[t] < 0;
            }
        const bool          log = positive || negative;
        std::vector<double> v;
        for (const auto &row : y)
          v.push_back(log ? std::log(std::abs(row[t])) : row[t]);
        const auto fit = linear_fit(u, v);
        if (fit.empty())
          continue;
        any                = true;
        const double goal  = log ? std::log(std::abs(targets[t].value)) : targets[t].value;
        const double width = log ? std::log1p(band(targets[t]) / std::abs(targets[t].value))
                                 : band(targets[t]);
        const double w     = targets[t].weight / (width * width);
        for (std::size_t i = 0; i < dim; ++i)
          {
            for (std::size_t j = 0; j < dim; ++j)
              M[i][j] += w * fit[i + 1] * fit[j + 1];
            rhs[i] += w * fit[i + 1] * (goal - fit[0]);
          }
      }
    if (!any)
      return {};
    if (!(radius > 0)) // no room: the anchor
      {
        std::vector<double> a(anchor);
        for (auto &v : a)
          v = std::clamp(v, 0.0, 1.0);
        return a;
      }
    // The step s from the anchor solves (M + lambda I) s = rhs - M anchor. A
    // light lambda keeps a direction no target sees where it is; a larger one
    // (Levenberg-Marquardt) shortens the step to the trust radius: |s| <=
    // |g| / lambda, so lambda = |g| / radius is short enough, and the least
    // such lambda is found by bisection on its logarithm.
    double trace = 0;
    for (std::size_t i = 0; i < dim; ++i)
      trace += M[i][i];
    std::vector<double> g = rhs;
    for (std::size_t i = 0; i < dim; ++i)
      for (std::size_t j = 0; j < dim; ++j)
        g[i] -= M[i][j] * anchor[j];
    auto step = [&](const double lambda, std::vector<double> &s) {
      auto A = M;
      for (std::size_t i = 0; i < dim; ++i)
        A[i][i] += lambda;
      s = g;
      return solve(A, s);
    };
    auto norm = [](const std::vector<double> &v) {
      double sum = 0;
      for (const double x : v)
        sum += x * x;
      return std::sqrt(sum);
    };
    const double light = 1e-6 * std::max(trace, 1e-300) / dim;
    // The full step, as (M + lambda I) x = rhs + lambda anchor.
    std::vector<double> x = rhs, s(dim);
    {
      auto A = M;
      for (std::size_t i = 0; i < dim; ++i)
        {
          A[i][i] += light;
          x[i] += light * anchor[i];
        }
      if (!solve(A, x))
        return {};
    }
    for (std::size_t i = 0; i < dim; ++i)
      s[i] = x[i] - anchor[i];
    if (!(std::isfinite(radius) && norm(s) > radius))
      {
        for (auto &v : x)
          v = std::clamp(v, 0.0, 1.0);
        return x;
      }
    double lo = std::log(light), hi = std::log(std::max(light, norm(g) / radius));
    for (int k = 0; k < 100 && hi - lo > 1e-10; ++k)
      {
        const double        mid = 0.5 * (lo + hi);
        std::vector<double> trial;
        if (step(std::exp(mid), trial) && norm(trial) > radius)
          lo = mid;
        else
          hi = mid;
      }
    if (!step(std::exp(hi), s))
      return {};
    for (std::size_t i = 0; i < dim; ++i)
      s[i] = std::clamp(anchor[i] + s[i], 0.0, 1.0);
    return s;
  }

  std::vector<std::pair<std::size_t, std::size_t>>
  conflicts(const std::vector<std::vector<double>> &sensitivity, const std::vector<Target> &targets,
            const std::vector<Result> &best)
  {
    // The descent direction of target i's r_i^2 in the normalised parameters:
    // -r_i s_i (s_i its relative sensitivities; the standard errors left out).
    const std::size_t                dim = sensitivity.empty() ? 0 : sensitivity.front().size();
    std::vector<std::vector<double>> g(targets.size(), std::vector<double>(dim, 0.0));
    for (std::size_t i = 0; i < targets.size(); ++i)
      for (std::size_t k = 0; k < dim; ++k)
        g[i][k] = -residual(targets[i], best[i]) * sensitivity[i][k];
    auto dot = [&](const std::vector<double> &a, const std::vector<double> &b) {
      double d = 0;
      for (std::size_t k = 0; k < dim; ++k)
        d += a[k] * b[k];
      return d;
    };
    auto off = [&](const std::size_t i) {
      return std::abs(best[i].mean - targets[i].value) / band(targets[i]);
    };
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    auto                                             add = [&](const std::size_t i, const std::size_t j) {
      if (std::find(pairs.begin(), pairs.end(), std::make_pair(j, i)) == pairs.end())
        pairs.push_back({i, j});
    };
    for (std::size_t i = 0; i < targets.size(); ++i)
      {
        const double gi = std::sqrt(dot(g[i], g[i]));
        if (met(targets[i], best[i]) || !(gi > 0))
          continue;
        for (std::size_t j = 0; j < targets.size(); ++j)
          {
            if (j == i || !std::isfinite(best[j].mean))
              continue;
            const double gj = std::sqrt(dot(g[j], g[j]));
            if (!met(targets[j], best[j]))
              {
                if (gj > 0 && dot(g[i], g[j]) / (gi * gj) < -0.3)
                  add(i, j);
                continue;
              }
            // j met: the step along i's descent that brings i to its
            // tolerance, and what it does to j against j's slack.
            const double along_i = std::abs(dot(sensitivity[i], g[i])) / gi;
            const double along_j = std::abs(dot(sensitivity[j], g[i])) / gi;
            if (!(along_i > 0))
              continue;
            const double step = (off(i) - 1) / along_i;
            if (step * along_j > 1 - off(j))
              add(i, j);
          }
      }
    return pairs;
  }

  Settings read_settings(const std::string &file)
  {
    if (!fs::exists(file))
      throw DeckError(file + ": no such calibration deck");
    Deck first(file);
    declare_top(first);
    first.parse(true);
    first.enter("calibration");
    const auto test_names = first.get_names("lab tests"), parameter_names = first.get_names("parameters"),
               target_names = first.get_names("targets");
    if (test_names.empty())
      first.fail("lab tests", "at least one lab test name");
    if (parameter_names.empty())
      first.fail("parameters", "at least one parameter name");
    if (target_names.empty())
      first.fail("targets", "at least one target name");
    first.leave();

    using namespace dealii::Patterns;
    const double inf = std::numeric_limits<double>::max();
    Deck         deck(file);
    declare_top(deck);
    for (const auto &name : test_names)
      {
        deck.enter("lab test " + name);
        deck.declare("deck", "", Anything(), "-", "The lab study's deck (relative to this deck's folder).");
        deck.declare("seed entry", "", Anything(), "-",
                     "'section/key' of its specimen seed (empty: 'seed' of the study's section).");
        deck.leave();
      }
    for (const auto &name : parameter_names)
      {
        deck.enter("parameter " + name);
        deck.declare("entries", "", List(Anything()), "-",
                     "'section/key' of the deck entries that take the value (each lab deck that "
                     "declares one), e.g. 'material grain/effective modulus'.");
        deck.declare("lower", "0", Double(-inf, inf), "-", "Lower bound.");
        deck.declare("upper", "1", Double(-inf, inf), "-", "Upper bound.");
        deck.declare("scale", "linear", Selection("linear|log"), "-",
                     "Searched on a linear or a log scale (log: moduli, strengths; needs lower > 0).");
        deck.declare("start", "", Anything(), "-", "Where the search may start (empty: none).");
        deck.declare("times parameter", "", Anything(), "-",
                     "Another parameter's name: the entries take this parameter's value times that one's "
                     "(a ratio searched between its bounds, say tensile strength = r x cohesion); empty: "
                     "the value itself.");
        deck.leave();
      }
    for (const auto &name : target_names)
      {
        deck.enter("target " + name);
        deck.declare("test", "", Anything(), "-", "The lab test whose summary holds it (empty: the first).");
        deck.declare("key", "", Anything(), "-",
                     "The top-level number of the test's summary.json, e.g. 'mean of the tests: "
                     "secant modulus E50 [Pa]'.");
        deck.declare("divided by", "", Anything(), "-",
                     "A second summary key: the target is the ratio key / this (e.g. UCS over BTS).");
        deck.declare("divided by test", "", Anything(), "-",
                     "The lab test of 'divided by' (empty: the same test).");
        deck.declare("value", "1", Double(-inf, inf), "-", "The measured value (not 0).");
        deck.declare("tolerance", "0.05", Double(1e-6, 10), "-", "Relative tolerance |result / value - 1|.");
        deck.declare("absolute tolerance", "0", Double(0, inf), "-",
                     "A tolerance |result - value| in the target's unit instead (0: the relative one); "
                     "a value of 0 needs it (a cohesion of a cohesionless soil, say).");
        deck.declare("weight", "1", Double(0, 1e6), "-", "Weight of its squared residual in the misfit.");
        deck.leave();
      }
    deck.parse(false);

    Settings s;
    s.file = fs::absolute(file).lexically_normal().string();
    deck.enter("calibration");
    for (const auto &seed : deck.get_names("seeds"))
      s.seeds.push_back(std::stoull(seed));
    if (s.seeds.empty())
      deck.fail("seeds", "at least one seed");
    if (std::set<std::uint64_t>(s.seeds.begin(), s.seeds.end()).size() != s.seeds.size())
      deck.fail("seeds", "seeds that differ");
    s.budget         = static_cast<std::size_t>(deck.get_integer("budget"));
    s.initial_points = static_cast<std::size_t>(deck.get_integer("initial points"));
    if (s.initial_points == 0)
      s.initial_points = 2 * parameter_names.size() + 1;
    s.design_seed    = static_cast<std::uint64_t>(deck.get_integer("design seed"));
    s.processes      = static_cast<std::size_t>(deck.get_integer("processes"));
    s.step_tolerance = deck.get_double("step tolerance");
    s.model_steps    = static_cast<std::size_t>(deck.get_integer("model steps"));
    s.model_radius   = deck.get_double("model radius");
    if (s.model_radius >= 2)
      s.model_radius = std::numeric_limits<double>::infinity();
    if (s.processes == 0)
      s.processes = std::max<long>(1, ::sysconf(_SC_NPROCESSORS_ONLN));
    s.output = deck.get_path("output directory");
    if (s.output.empty())
      deck.fail("output directory", "a folder");
    s.output = fs::absolute(s.output).lexically_normal().string();
    if (s.budget < test_names.size() * s.seeds.size())
      deck.fail("budget", "at least one point's runs (lab tests x seeds = " +
                              std::to_string(test_names.size() * s.seeds.size()) + ")");
    deck.leave();

    std::vector<LoadedDeck> loaded;
    for (const auto &name : test_names)
      {
        deck.enter("lab test " + name);
        LabTest t;
        t.name = name;
        t.deck = deck.get_path("deck");
        if (t.deck.empty() || !fs::exists(t.deck))
          deck.fail("deck", "the file of a lab study's deck");
        t.deck = fs::absolute(t.deck).lexically_normal().string();
        loaded.push_back(load_deck(t.deck)); // its own errors name its file
        t.out_section = loaded.back().entry->output_section;
        t.seed_entry  = deck.get("seed entry");
        if (t.seed_entry.empty())
          t.seed_entry = t.out_section + "/seed";
        const auto [sections, key] = entry_path(t.seed_entry);
        if (key.empty() || !loaded.back().deck->declares(sections, key))
          deck.fail("seed entry", "'section/key' of an entry of " + t.deck + " (the " +
                                      loaded.back().setup.study + " study)");
        s.tests.push_back(t);
        deck.leave();
      }

    for (const auto &name : parameter_names)
      {
        deck.enter("parameter " + name);
        Parameter p;
        p.name    = name;
        p.entries = deck.get_names("entries");
        p.lower   = deck.get_double("lower");
        p.upper   = deck.get_double("upper");
        p.log     = deck.get("scale") == "log";
        if (!(p.upper > p.lower))
          deck.fail("upper", "a value above lower (" + digits(p.lower) + ")");
        if (p.log && !(p.lower > 0))
          deck.fail("lower", "a positive lower bound on a log scale");
        const std::string start = deck.get("start");
        if (!start.empty())
          {
            char        *end = nullptr;
            const double v   = std::strtod(start.c_str(), &end);
            if (*end != '\0' || !std::isfinite(v) || v < p.lower || v > p.upper)
              deck.fail("start", "a number between lower and upper");
            p.start = v;
          }
        if (p.entries.empty())
          deck.fail("entries", "at least one 'section/key' of a lab deck's entry");
        p.times = deck.get("times parameter");
        s.parameters.push_back(p);
        deck.leave();
      }
    // The ratios' factors, then the entries with the values they will take.
    for (auto &p : s.parameters)
      {
        deck.enter("parameter " + p.name);
        if (!p.times.empty())
          {
            const auto other = std::find_if(s.parameters.begin(), s.parameters.end(),
                                            [&](const Parameter &q) { return q.name == p.times; });
            if (other == s.parameters.end() || other->name == p.name)
              deck.fail("times parameter", "the name of another parameter ('" + p.times + "' is not)");
            if (!other->times.empty())
              deck.fail("times parameter", "a parameter that is not a ratio itself ('" + p.times +
                                               "' is 'times parameter = " + other->times + "')");
            p.times_index = static_cast<std::size_t>(other - s.parameters.begin());
          }
        std::vector<double> values = {p.lower, p.upper};
        if (!p.times.empty())
          {
            const auto &o = s.parameters[p.times_index];
            values        = {p.lower * o.lower, p.lower * o.upper, p.upper * o.lower, p.upper * o.upper};
          }
        for (const auto &entry : p.entries)
          {
            const auto [sections, key] = entry_path(entry);
            bool declared              = false;
            for (std::size_t t = 0; t < loaded.size(); ++t)
              if (!key.empty() && loaded[t].deck->declares(sections, key))
                {
                  declared = true;
                  for (const double v : values)
                    if (!accepts(loaded[t].deck->prm(), sections, key, digits(v)))
                      deck.fail("lower", "bounds that '" + entry + "' of " + s.tests[t].deck + " allows" +
                                             (p.times.empty() ? std::string()
                                                              : " (times those of '" + p.times + "')"));
                }
            if (!declared)
              deck.fail("entries", "'section/key' of an entry a lab deck declares ('" + entry +
                                       "' is not; see 'demfem print-parameters')");
          }
        deck.leave();
      }

    auto test_index = [&](const std::string &key) {
      const std::string name = deck.get(key);
      if (name.empty())
        return std::size_t(0);
      for (std::size_t t = 0; t < s.tests.size(); ++t)
        if (s.tests[t].name == name)
          return t;
      deck.fail(key, "one of the lab tests (" + deck.get(key) + " is not)");
    };
    for (const auto &name : target_names)
      {
        deck.enter("target " + name);
        Target t;
        t.name         = name;
        t.test         = test_index("test");
        t.key          = deck.get("key");
        t.divisor_key  = deck.get("divided by");
        t.divisor_test = deck.get("divided by test").empty() ? t.test : test_index("divided by test");
        t.value        = deck.get_double("value");
        t.tolerance    = deck.get_double("tolerance");
        t.weight       = deck.get_double("weight");
        t.absolute     = deck.get_double("absolute tolerance");
        if (t.key.empty())
          deck.fail("key", "a top-level number of the lab test's summary.json");
        if (!(std::abs(t.value) > 0) && !(t.absolute > 0))
          deck.fail("value", "a value other than 0, or an 'absolute tolerance' (the tolerance is relative)");
        s.targets.push_back(t);
        deck.leave();
      }
    return s;
  }

  namespace
  {
    /// The MPI ranks of a calibration run as one job; one rank without mpiexec.
    struct Ranks
    {
      int rank = 0, size = 1;
    };

    Ranks ranks()
    {
      Ranks r;
      int   initialised = 0;
      MPI_Initialized(&initialised);
      if (initialised)
        {
          MPI_Comm_rank(MPI_COMM_WORLD, &r.rank);
          MPI_Comm_size(MPI_COMM_WORLD, &r.size);
        }
      return r;
    }

    void barrier()
    {
      if (ranks().size > 1)
        MPI_Barrier(MPI_COMM_WORLD);
    }

    /// The environment of a lab-test run: `threads` OpenMP threads, and none
    /// of the MPI launcher's variables (a run is a process of its own).
    std::vector<std::string> child_environment(const std::size_t threads)
    {
      std::vector<std::string> env;
      for (char **e = environ; *e; ++e)
        {
          const std::string v = *e;
          if (v.rfind("OMP_NUM_THREADS=", 0) == 0 || v.rfind("OMPI_", 0) == 0 || v.rfind("PMIX_", 0) == 0 ||
              v.rfind("PMI_", 0) == 0)
            continue;
          env.push_back(v);
        }
      env.push_back("OMP_NUM_THREADS=" + std::to_string(threads));
      return env;
    }

    /// The folder of point `index` (from 0) under points/: "0001", ...
    std::string point_name(const std::size_t index)
    {
      char name[24];
      std::snprintf(name, sizeof(name), "%04zu", index + 1);
      return name;
    }

    /// Deck entries 'section/.../key' with their values as deck sections,
    /// grouped by section path in the order each path first appears.
    std::string sections_text(const std::vector<std::pair<std::string, std::string>> &entries)
    {
      std::map<std::vector<std::string>, std::vector<std::pair<std::string, std::string>>> by_section;
      std::vector<std::vector<std::string>>                                                order;
      for (const auto &[entry, value] : entries)
        {
          const auto [sections, key] = entry_path(entry);
          if (!by_section.count(sections))
            order.push_back(sections);
          by_section[sections].push_back({key, value});
        }
      std::ostringstream d;
      for (const auto &sections : order)
        {
          std::string indent;
          for (const auto &section : sections)
            {
              d << indent << "subsection " << section << "\n";
              indent += "  ";
            }
          for (const auto &[key, value] : by_section[sections])
            d << indent << "set " << key << " = " << value << "\n";
          for (std::size_t k = sections.size(); k-- > 0;)
            d << std::string(2 * k, ' ') << "end\n";
        }
      return d.str();
    }

    /// One lab-test run: a deck that includes the lab deck and sets the
    /// point's values, the seed and the output directory.
    struct Run
    {
      std::size_t   point = 0, test = 0;
      std::uint64_t seed = 0;
      fs::path      deck, out;
      int           code = -1; ///< the exit code; -1: not run
    };

    class Calibration
    {
    public:
      Calibration(const Settings &s, std::string executable)
          : s_(s), executable_(std::move(executable)), started_(std::chrono::steady_clock::now())
      {
        for (const auto &test : s_.tests)
          {
            const LoadedDeck lab = load_deck(test.deck);
            applies_.emplace_back();
            for (const auto &p : s_.parameters)
              {
                applies_.back().emplace_back();
                for (const auto &entry : p.entries)
                  {
                    const auto [sections, key] = entry_path(entry);
                    applies_.back().back().push_back(lab.deck->declares(sections, key));
                  }
              }
          }
      }

      int run();

    private:
      struct Point
      {
        std::vector<double> u, x;
        std::vector<Result> results;
        std::string         phase;
        double              misfit = 0;
      };

      const Point &evaluate(const std::vector<std::vector<double>> &batch, const std::string &phase);
      std::string  deck_text(const Run &r, const std::vector<double> &x) const;
      void         run_all(std::vector<Run> &runs);
      double       value_of(const Run &run, const std::string &key, const Target &t) const;
      void         write_outputs(const std::string &status, const std::string &reason);
      std::size_t  best() const;
      bool         all_met(const Point &p) const;
      void         progress(const std::string &what);

      static double objective(unsigned n, const double *u, double *grad, void *self);

      const Settings                       &s_;
      std::string                           executable_;
      std::vector<Point>                    points_;
      std::map<std::vector<double>, size_t> known_;
      std::size_t                           runs_ = 0, runs_new_ = 0;
      std::chrono::steady_clock::time_point started_;
      double                                run_seconds_ = 0;
      bool                                  stop_met_ = false, stop_budget_ = false;
      std::vector<std::vector<double>>      sensitivity_;
      std::size_t                           design_points_ = 0;
      nlopt_opt                             opt_           = nullptr;
      /// applies_[test][parameter][entry]: the test's deck declares the entry.
      std::vector<std::vector<std::vector<bool>>> applies_;
    };

    std::string Calibration::deck_text(const Run &r, const std::vector<double> &x) const
    {
      std::vector<std::pair<std::string, std::string>> entries;
      const auto                                       values = entry_values(s_.parameters, x);
      for (std::size_t k = 0; k < s_.parameters.size(); ++k)
        for (std::size_t e = 0; e < s_.parameters[k].entries.size(); ++e)
          if (applies_[r.test][k][e])
            entries.push_back({s_.parameters[k].entries[e], digits(values[k])});
      entries.push_back({s_.tests[r.test].seed_entry, std::to_string(r.seed)});
      entries.push_back({s_.tests[r.test].out_section + "/output directory", r.out.string()});
      std::ostringstream d;
      d << "# Point " << r.point + 1 << " of the calibration " << s_.file << ", lab test '"
        << s_.tests[r.test].name << "', seed " << r.seed
        << " (written by demfem calibrate; run it again with 'demfem run' on this file).\n"
        << "include " << s_.tests[r.test].deck << "\n"
        << sections_text(entries);
      return d.str();
    }

    void Calibration::run_all(std::vector<Run> &runs)
    {
      const Ranks       me      = ranks();
      const std::size_t before  = runs_;
      const std::size_t threads = std::max<std::size_t>(
          1, static_cast<std::size_t>(std::max<long>(1, ::sysconf(_SC_NPROCESSORS_ONLN))) / s_.processes);
      const auto          env = child_environment(threads);
      std::vector<char *> envp;
      for (const auto &e : env)
        envp.push_back(const_cast<char *>(e.c_str()));
      envp.push_back(nullptr);
      std::map<pid_t, std::size_t>                       running;
      std::size_t                                        ended = 0;
      std::vector<std::chrono::steady_clock::time_point> began(runs.size());
      auto                                               wait_one = [&] {
        const auto [pid, code] = wait_for_child();
        const auto it          = running.find(pid);
        if (it == running.end())
          return;
        Run &r = runs[it->second];
        r.code = code;
        dem::io::write_file_atomically((r.out / "exit code").string(), std::to_string(r.code) + "\n");
        run_seconds_ +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - began[it->second]).count();
        ++runs_new_;
        running.erase(it);
        ++ended;
        ++runs_;
        if (runs.size() > s_.tests.size() * s_.seeds.size()) // a batch of points: say how far it is
          progress(std::to_string(ended) + " of the batch's " + std::to_string(runs.size()) + " runs done");
      };
      for (std::size_t k = 0; k < runs.size(); ++k)
        {
          Run &r = runs[k];
          // Read back a run made before with the same deck.
          const fs::path    code_file = r.out / "exit code";
          const std::string text      = deck_text(r, points_[r.point].x);
          if (fs::exists(code_file) && fs::exists(r.deck) && read_text(r.deck) == text)
            {
              r.code = std::stoi(read_text(code_file));
              ++runs_;
              continue;
            }
          if (k % static_cast<std::size_t>(me.size) != static_cast<std::size_t>(me.rank))
            continue; // another rank's
          while (running.size() >= s_.processes)
            wait_one();
          fs::remove_all(r.out);
          fs::create_directories(r.out);
          dem::io::write_file_atomically(r.deck.string(), text);
          const std::string log    = (r.out / "log.txt").string();
          const std::string deck   = r.deck.string();
          char             *argv[] = {const_cast<char *>("demfem"), const_cast<char *>("run"),
                                      const_cast<char *>("--quiet"), const_cast<char *>(deck.c_str()), nullptr};
          std::cout.flush();
          const pid_t parent = ::getpid();
          const pid_t pid    = ::fork();
          if (pid < 0)
            throw std::runtime_error("calibrate: no process could be started for " + deck);
          if (pid == 0)
            {
              // A run dies with the calibration (a killed calibration leaves no
              // run writing behind it), its output in its folder's log.txt.
              ::prctl(PR_SET_PDEATHSIG, SIGKILL);
              if (::getppid() != parent)
                std::_Exit(3);
              const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
              const int in = ::open("/dev/null", O_RDONLY);
              if (fd >= 0 && in >= 0)
                {
                  ::dup2(fd, STDOUT_FILENO);
                  ::dup2(fd, STDERR_FILENO);
                  ::dup2(in, STDIN_FILENO);
                }
              ::execve(executable_.c_str(), argv, envp.data());
              std::_Exit(127);
            }
          began[k]     = std::chrono::steady_clock::now();
          running[pid] = k;
        }
      while (!running.empty())
        wait_one();
      barrier();
      for (auto &r : runs)
        if (r.code < 0)
          {
            const fs::path code_file = r.out / "exit code";
            r.code                   = fs::exists(code_file) ? std::stoi(read_text(code_file)) : 3;
          }
      runs_ = before + runs.size(); // (with the other ranks' runs)
    }

    double Calibration::value_of(const Run &run, const std::string &key, const Target &t) const
    {
      if (run.code != 0)
        return std::numeric_limits<double>::quiet_NaN();
      const fs::path file  = run.out / "summary.json";
      bool           found = false;
      const double   v     = summary_number(read_text(file), key, found);
      if (!found)
        throw DeckError(s_.file + ", section 'target " + t.name + "', key '" +
                        (key == t.key ? std::string("key") : std::string("divided by")) +
                        "': expected a top-level number of the summary.json of lab test '" +
                        s_.tests[run.test].name + "', got '" + key + "' (" + file.string() + " has none)");
      return v;
    }

    const Calibration::Point &Calibration::evaluate(const std::vector<std::vector<double>> &batch,
                                                    const std::string                      &phase)
    {
      std::vector<Run>         runs;
      std::vector<std::size_t> indices;
      for (const auto &u : batch)
        {
          const auto known = known_.find(u);
          if (known != known_.end())
            {
              indices.push_back(known->second);
              continue;
            }
          Point p;
          p.u     = u;
          p.phase = phase;
          for (std::size_t k = 0; k < s_.parameters.size(); ++k)
            p.x.push_back(from_unit(s_.parameters[k], u[k]));
          const std::size_t index = points_.size();
          points_.push_back(p);
          known_[u] = index;
          indices.push_back(index);
          const fs::path folder = fs::path(s_.output) / "points" / point_name(index);
          for (std::size_t t = 0; t < s_.tests.size(); ++t)
            for (const auto seed : s_.seeds)
              {
                Run r;
                r.point                = index;
                r.test                 = t;
                r.seed                 = seed;
                const std::string base = s_.tests[t].name + "_seed_" + std::to_string(seed);
                r.deck                 = folder / (base + ".prm");
                r.out                  = folder / base;
                runs.push_back(r);
              }
        }
      run_all(runs);
      for (const std::size_t index : indices)
        {
          Point &p = points_[index];
          if (!p.results.empty())
            continue;
          for (const auto &t : s_.targets)
            {
              std::vector<double> values;
              for (const auto seed : s_.seeds)
                {
                  auto find = [&](const std::size_t test) -> const Run & {
                    for (const auto &r : runs)
                      if (r.point == index && r.test == test && r.seed == seed)
                        return r;
                    throw std::logic_error("calibrate: a run is missing");
                  };
                  double v = value_of(find(t.test), t.key, t);
                  if (!t.divisor_key.empty())
                    v /= value_of(find(t.divisor_test), t.divisor_key, t);
                  values.push_back(v);
                }
              p.results.push_back(summarise(values));
            }
          p.misfit = misfit(s_.targets, p.results);
        }
      write_outputs("running", "");
      return points_[indices.back()];
    }

    bool Calibration::all_met(const Point &p) const
    {
      for (std::size_t t = 0; t < s_.targets.size(); ++t)
        if (!met(s_.targets[t], p.results[t]))
          return false;
      return true;
    }

    std::size_t Calibration::best() const
    {
      // A point that meets every target before any that does not, then the least misfit.
      std::size_t b = 0;
      for (std::size_t k = 1; k < points_.size(); ++k)
        {
          const bool mk = !points_[k].results.empty() && all_met(points_[k]),
                     mb = !points_[b].results.empty() && all_met(points_[b]);
          if ((mk && !mb) || (mk == mb && points_[k].misfit < points_[b].misfit))
            b = k;
        }
      return b;
    }

    void Calibration::progress(const std::string &what)
    {
      if (ranks().rank != 0 || quiet())
        return;
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
      std::ostringstream line;
      line << "calibration: " << runs_ << " of at most " << s_.budget << " runs";
      if (!points_.empty() && !points_[best()].results.empty())
        line << ", best misfit " << points_[best()].misfit << " (point " << best() + 1 << ")";
      if (runs_new_ > 0)
        {
          // Each new run took run_seconds_ / runs_new_ of a process; s_.processes at a time.
          const double per_run = run_seconds_ / runs_new_ / std::max<std::size_t>(1, s_.processes);
          line << ", at most " << clock_time(per_run * (s_.budget > runs_ ? s_.budget - runs_ : 0))
               << " left";
        }
      line << " [" << clock_time(elapsed) << "]: " << what;
      std::cout << line.str() << std::endl;
    }

    double Calibration::objective(const unsigned n, const double *u, double *, void *self)
    {
      auto             &c         = *static_cast<Calibration *>(self);
      const std::size_t per_point = c.s_.tests.size() * c.s_.seeds.size();
      if (c.runs_ + per_point > c.s_.budget)
        {
          c.stop_budget_ = true;
          nlopt_force_stop(c.opt_);
          return HUGE_VAL;
        }
      const Point &p = c.evaluate({std::vector<double>(u, u + n)}, "search");
      c.progress("search point " + std::to_string(c.known_.at(p.u) + 1) + ", misfit " +
                 json_number(p.misfit));
      if (c.all_met(p))
        {
          c.stop_met_ = true; // every target within its tolerance: done
          nlopt_force_stop(c.opt_);
        }
      return p.misfit;
    }

    int Calibration::run()
    {
      const std::size_t n         = s_.parameters.size();
      const std::size_t per_point = s_.tests.size() * s_.seeds.size();
      fs::create_directories(fs::path(s_.output) / "points");
      if (ranks().rank == 0)
        open_progress_file((fs::path(s_.output) / "progress.json").string(), "calibration");

      // The design: the start (where given) and the Latin hypercube, as many
      // points as the budget allows, run side by side.
      std::vector<std::vector<double>> design;
      std::vector<double>              start(n, 0.5);
      bool                             given = true;
      for (std::size_t k = 0; k < n; ++k)
        if (std::isfinite(s_.parameters[k].start))
          start[k] = to_unit(s_.parameters[k], s_.parameters[k].start);
        else
          given = false;
      if (given)
        design.push_back(start);
      for (const auto &u : latin_hypercube(s_.initial_points, n, s_.design_seed))
        design.push_back(u);
      design.resize(std::min(design.size(), std::max<std::size_t>(1, s_.budget / per_point)));
      progress("design of " + std::to_string(design.size()) + " points");
      evaluate(design, "design");
      design_points_ = points_.size();
      // The design's points and their mean results.
      std::vector<std::vector<double>> u, y;
      for (const auto &p : points_)
        {
          u.push_back(p.u);
          std::vector<double> row;
          for (const auto &r : p.results)
            row.push_back(r.mean);
          y.push_back(row);
        }
      sensitivity_ = sensitivities(u, y, s_.targets);

      // Model points: where linear fits over the points so far (ln of a
      // result that keeps its sign) meet the targets best, a step to near the
      // targets that the noise of single points does not divert, within a
      // trust radius of the best point (none at first, by default): a step
      // that did not improve the best halves it, to half that step's length.
      double radius = s_.model_radius;
      for (std::size_t step = 0;
           step < s_.model_steps && !all_met(points_[best()]) && runs_ + 2 * per_point <= s_.budget; ++step)
        {
          const double              before = points_[best()].misfit;
          const std::vector<double> anchor = points_[best()].u;
          const auto                model  = model_point(u, y, s_.targets, anchor, radius);
          if (model.empty() || known_.count(model) > 0) // nothing new to learn from the fits
            break;
          const Point &p = evaluate({model}, "model");
          progress("model point " + std::to_string(known_.at(p.u) + 1) + " (trust radius " +
                   (std::isfinite(radius) ? json_number(radius) : std::string("none")) + "), misfit " +
                   json_number(p.misfit));
          double length = 0; // of the step taken
          for (std::size_t k = 0; k < n; ++k)
            length += (p.u[k] - anchor[k]) * (p.u[k] - anchor[k]);
          length = std::sqrt(length);
          radius = p.misfit < before ? radius : 0.5 * std::min(radius, length);
          u.push_back(p.u);
          y.emplace_back();
          for (const auto &r : p.results)
            y.back().push_back(r.mean);
        }

      // The search, from the best point so far.
      std::string reason;
      if (all_met(points_[best()]))
        {
          stop_met_ = true;
          reason    = "every target met by the design and its model points";
        }
      else if (runs_ + per_point > s_.budget)
        reason = "the budget of runs is spent";
      else
        {
          nlopt_opt opt = nlopt_create(n >= 2 ? NLOPT_LN_BOBYQA : NLOPT_LN_COBYLA, static_cast<unsigned>(n));
          // From the best point of the design and its model.
          std::vector<double> lo(n, 0.0), hi(n, 1.0), u0 = points_[best()].u, step(n, 0.25);
          nlopt_set_lower_bounds(opt, lo.data());
          nlopt_set_upper_bounds(opt, hi.data());
          nlopt_set_min_objective(opt, &Calibration::objective, this);
          nlopt_set_xtol_abs1(opt, s_.step_tolerance);
          for (std::size_t k = 0; k < n; ++k) // the first steps inside the bounds
            step[k] = std::max(0.05, std::min({0.25, u0[k], 1 - u0[k]}));
          nlopt_set_initial_step(opt, step.data());
          double f          = 0;
          opt_              = opt;
          const auto result = nlopt_optimize(opt, u0.data(), &f);
          if (stop_met_ || all_met(points_[best()]))
            {
              stop_met_ = true;
              reason    = "every target met";
            }
          else if (stop_budget_)
            reason = "the budget of runs is spent";
          else if (result == NLOPT_XTOL_REACHED || result == NLOPT_SUCCESS)
            reason = "the search converged (its steps below the step tolerance)";
          else
            reason = std::string("the search stopped (NLopt: ") + nlopt_result_to_string(result) + ")";
          nlopt_destroy(opt);
        }
      progress(reason);
      write_outputs(stop_met_ ? "every target met" : "best compromise", reason);
      if (ranks().rank == 0)
        {
          finish_progress_file("completed", reason);
          run_plot_script("plot_calibration.py", {s_.output});
        }
      return stop_met_ ? 0 : 4;
    }

    void Calibration::write_outputs(const std::string &status, const std::string &reason)
    {
      if (ranks().rank != 0 || points_.empty() || points_.back().results.empty())
        return;
      const fs::path out = s_.output;
      // calibration.csv: every point.
      std::ostringstream csv;
      csv << "# demfem calibration " << s_.file << ": every point, its micro-parameters, each target's mean "
          << "over the seeds with its standard error, and the misfit\npoint,phase,runs";
      for (const auto &p : s_.parameters)
        csv << "," << p.name;
      for (const auto &t : s_.targets)
        csv << "," << t.name << "," << t.name << " standard error," << t.name << " seeds";
      csv << ",misfit,all targets met";
      for (const auto &p : s_.parameters)
        if (!p.times.empty())
          csv << "," << p.name << " x " << p.times;
      csv << "\n";
      for (std::size_t k = 0; k < points_.size(); ++k)
        {
          const auto &p = points_[k];
          if (p.results.empty())
            continue;
          csv << k + 1 << "," << p.phase << "," << s_.tests.size() * s_.seeds.size();
          for (const double x : p.x)
            csv << "," << json_number(x);
          for (const auto &r : p.results)
            csv << "," << json_number(r.mean) << "," << json_number(r.standard_error) << "," << r.seeds;
          csv << "," << json_number(p.misfit) << "," << (all_met(p) ? 1 : 0);
          const auto values = entry_values(s_.parameters, p.x);
          for (std::size_t j = 0; j < s_.parameters.size(); ++j)
            if (!s_.parameters[j].times.empty())
              csv << "," << json_number(values[j]);
          csv << "\n";
        }
      dem::io::write_file_atomically((out / "calibration.csv").string(), csv.str());

      const std::size_t b  = best();
      const Point      &bp = points_[b];
      // calibrated.prm: the best values as deck sections; calibrated_materials.prm
      // the material sections alone.
      std::vector<std::pair<std::string, std::string>> entries, material_entries;
      const auto                                       values = entry_values(s_.parameters, bp.x);
      for (std::size_t k = 0; k < s_.parameters.size(); ++k)
        for (const auto &entry : s_.parameters[k].entries)
          {
            entries.push_back({entry, digits(values[k])});
            if (entry.rfind("material ", 0) == 0)
              material_entries.push_back(entries.back());
          }
      const std::string head = "# The calibrated micro-parameters of " +
                               fs::path(s_.file).filename().string() + ": point " + std::to_string(b + 1) +
                               ", misfit " + json_number(bp.misfit) +
                               (all_met(bp) ? ", every target met"
                                            : ", the best compromise (not every target met)") +
                               ".\n";
      std::ostringstream prm;
      prm << head
          << "# Paste these sections into the lab decks (calibrated_TEST.prm: each lab test's own, to "
             "'include' "
             "at the end of its deck).\n"
          << sections_text(entries);
      for (std::size_t t = 0; t < s_.tests.size(); ++t)
        {
          std::vector<std::pair<std::string, std::string>> own;
          for (std::size_t k = 0; k < s_.parameters.size(); ++k)
            for (std::size_t e = 0; e < s_.parameters[k].entries.size(); ++e)
              if (applies_[t][k][e])
                own.push_back({s_.parameters[k].entries[e], digits(values[k])});
          dem::io::write_file_atomically((out / ("calibrated_" + s_.tests[t].name + ".prm")).string(),
                                         head + "# The entries of lab test '" + s_.tests[t].name + "' (" +
                                             fs::path(s_.tests[t].deck).filename().string() +
                                             "): 'include' this file at the end of its deck.\n" +
                                             sections_text(own));
        }
      dem::io::write_file_atomically(
          (out / "calibrated_materials.prm").string(),
          head +
              "# Its material sections alone: 'include' this file at the end of a deck with materials of "
              "these "
              "names\n# (a model deck, the slope's say) to give them the calibrated values.\n" +
              sections_text(material_entries));
      dem::io::write_file_atomically((out / "calibrated.prm").string(), prm.str());

      // summary.json.
      const auto         pairs = status == "running" ? std::vector<std::pair<std::size_t, std::size_t>>()
                                                     : conflicts(sensitivity_, s_.targets, bp.results);
      std::ostringstream message;
      if (!pairs.empty())
        {
          message << "the targets cannot be met together:";
          for (std::size_t k = 0; k < pairs.size(); ++k)
            message << (k ? ";" : "") << " '" << s_.targets[pairs[k].first].name << "' and '"
                    << s_.targets[pairs[k].second].name << "' pull against each other";
        }
      else if (status == "best compromise")
        message
            << "not every target met within the budget; no two targets pull against each other at the best "
               "point";
      std::ostringstream json;
      json << "{\n  \"study\": \"calibration\",\n  \"deck\": " << json_string(s_.file)
           << ",\n  \"status\": " << json_string(status) << ",\n  \"stop reason\": " << json_string(reason)
           << ",\n  \"conflicts\": " << json_string(message.str()) << ",\n  \"points\": " << points_.size()
           << ",\n  \"design points\": " << design_points_ << ",\n  \"runs\": " << runs_
           << ",\n  \"runs made\": " << runs_new_ << ",\n  \"budget [runs]\": " << s_.budget
           << ",\n  \"seeds per point\": " << s_.seeds.size() << ",\n  \"best point\": " << b + 1
           << ",\n  \"best point folder\": " << json_string((fs::path("points") / point_name(b)).string())
           << ",\n  \"best misfit\": " << json_number(bp.misfit)
           << ",\n  \"every target met\": " << (all_met(bp) ? "true" : "false");
      for (std::size_t k = 0; k < s_.parameters.size(); ++k)
        json << ",\n  " << json_string("best " + s_.parameters[k].name) << ": " << json_number(bp.x[k]);
      for (std::size_t t = 0; t < s_.targets.size(); ++t)
        {
          const auto &tg = s_.targets[t];
          const auto &r  = bp.results[t];
          json << ",\n  " << json_string("target " + tg.name) << ": " << json_number(tg.value) << ",\n  "
               << json_string("result " + tg.name) << ": " << json_number(r.mean) << ",\n  "
               << json_string("standard error " + tg.name) << ": " << json_number(r.standard_error) << ",\n  "
               << json_string("met " + tg.name) << ": " << (met(tg, r) ? "true" : "false");
        }
      json << ",\n  \"parameters\": [";
      for (std::size_t k = 0; k < s_.parameters.size(); ++k)
        {
          const auto &p = s_.parameters[k];
          json << (k ? "," : "") << "\n    {\"name\": " << json_string(p.name)
               << ", \"lower\": " << json_number(p.lower) << ", \"upper\": " << json_number(p.upper)
               << ", \"scale\": \"" << (p.log ? "log" : "linear") << "\", \"best\": " << json_number(bp.x[k]);
          if (!p.times.empty())
            json << ", \"times parameter\": " << json_string(p.times)
                 << ", \"entry value\": " << json_number(values[k]);
          json << "}";
        }
      json << "\n  ],\n  \"targets\": [";
      for (std::size_t t = 0; t < s_.targets.size(); ++t)
        {
          const auto &tg = s_.targets[t];
          const auto &r  = bp.results[t];
          json << (t ? "," : "") << "\n    {\"name\": " << json_string(tg.name)
               << ", \"test\": " << json_string(s_.tests[tg.test].name)
               << ", \"key\": " << json_string(tg.key);
          if (!tg.divisor_key.empty())
            json << ", \"divided by\": " << json_string(tg.divisor_key)
                 << ", \"divided by test\": " << json_string(s_.tests[tg.divisor_test].name);
          json << ", \"value\": " << json_number(tg.value) << ", \"tolerance\": " << json_number(tg.tolerance)
               << ", \"absolute tolerance\": " << json_number(tg.absolute)
               << ", \"weight\": " << json_number(tg.weight) << ", \"result\": " << json_number(r.mean)
               << ", \"standard error\": " << json_number(r.standard_error) << ", \"seeds\": " << r.seeds
               << ", \"met\": " << (met(tg, r) ? "true" : "false") << ", \"sensitivity\": {";
          for (std::size_t k = 0; k < s_.parameters.size(); ++k)
            json << (k ? ", " : "") << json_string(s_.parameters[k].name) << ": "
                 << json_number(sensitivity_.empty() ? std::numeric_limits<double>::quiet_NaN()
                                                     : sensitivity_[t][k]);
          json << "}}";
        }
      json << "\n  ],\n  \"wall clock [s]\": "
           << json_number(std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count())
           << "\n}\n";
      dem::io::write_file_atomically((out / "summary.json").string(), json.str());
      ProgressReport report;
      report.stage = "calibration: " + std::to_string(runs_) + " of at most " + std::to_string(s_.budget) +
                     " runs";
      report.share = std::min(1.0, static_cast<double>(runs_) / s_.budget);
      report_progress(report);
    }
  } // namespace

  int calibrate(const Settings &settings, const std::string &executable)
  {
    Calibration c(settings, executable);
    return c.run();
  }

  int run_calibration(const std::string &file, const std::string &executable)
  {
    const Settings s = read_settings(file);
    return calibrate(s, executable);
  }
} // namespace studies::calibration
