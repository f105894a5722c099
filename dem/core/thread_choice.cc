#include <dem/core/thread_choice.h>

#include <omp.h>

#include <chrono>
#include <optional>

namespace dem
{
  ThreadChooser::ThreadChooser(const int max_threads, const Settings settings, std::function<double()> clock)
      : max_threads_(max_threads), settings_(settings), clock_(std::move(clock)), chosen_(max_threads)
  {
    if (!clock_)
      clock_ = [] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
      };
    phase_start_ = clock_();
  }

  int ThreadChooser::before_step()
  {
    if (max_threads_ <= 1)
      return 1;
    const double now     = clock_();
    const double elapsed = now - phase_start_;
    ++steps_;
    // The steps since the phase began, each timed whole: `steps_ - 1` have run.
    const bool timed = steps_ - 1 >= settings_.min_steps && elapsed >= settings_.window;
    auto       next  = [&](const Phase p) {
      phase_       = p;
      phase_start_ = now;
      steps_       = 1;
    };
    switch (phase_)
      {
      case Phase::warm_up: // the first steps (the first neighbour search) are not typical
        if (timed)
          next(Phase::timing_all);
        return max_threads_;
      case Phase::timing_all:
        if (!timed)
          return max_threads_;
        rate_all_ = (steps_ - 1) / elapsed;
        next(Phase::timing_one);
        return 1;
      case Phase::timing_one:
        if (!timed)
          return 1;
        rate_one_ = (steps_ - 1) / elapsed;
        chosen_   = rate_all_ > (1 + settings_.margin) * rate_one_ ? max_threads_ : 1;
        ++choices_;
        next(Phase::chosen);
        return chosen_;
      case Phase::chosen:
        if (elapsed < settings_.interval)
          return chosen_;
        next(Phase::timing_all);
        return max_threads_;
      }
    return chosen_;
  }

  namespace
  {
    struct ProcessChoice
    {
      bool                         on = false;
      ThreadChooser::Settings      settings;
      std::optional<ThreadChooser> chooser; // made at the first step, with the threads OpenMP has then
      int                          max_threads = 0; // what OpenMP had then, given back when the choice ends
    };
    ProcessChoice &process_choice()
    {
      static ProcessChoice c;
      return c;
    }
  } // namespace

  void choose_threads_by_measuring(const bool on, const ThreadChooser::Settings settings)
  {
    ProcessChoice &c = process_choice();
    if (c.chooser)
      omp_set_num_threads(c.max_threads);
    c.chooser.reset();
    c.on       = on;
    c.settings = settings;
  }

  ThreadChooser *thread_chooser()
  {
    ProcessChoice &c = process_choice();
    if (!c.on)
      return nullptr;
    if (!c.chooser)
      {
        c.max_threads = omp_get_max_threads();
        c.chooser.emplace(c.max_threads, c.settings);
      }
    return &*c.chooser;
  }
} // namespace dem
