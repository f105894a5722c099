// How many threads the DEM kernels use: as many as pay, measured while the
// model runs.
#pragma once

#include <functional>

namespace dem
{
  /**
   * Chooses between all the threads and one by timing the steps with each.
   * A small or light model (few contacts per particle) steps faster on one
   * thread than on two, where the threads' start and barriers cost more than
   * they share; so does any model when another job holds the other cores.
   * Every `interval` seconds the chooser times a window of steps (at least
   * `window` seconds and `min_steps` steps) with all threads and one with
   * one thread, and keeps one thread unless all are faster by `margin`
   * (0.05: 5 % more steps per second). Results do not depend on it: the
   * kernels give the same bits for any number of threads.
   */
  class ThreadChooser
  {
  public:
    struct Settings
    {
      double interval  = 30;   ///< [s] between choices
      double window    = 0.3;  ///< [s] of steps timed per setting, at least
      int    min_steps = 20;   ///< steps timed per setting, at least
      double margin    = 0.05; ///< share by which all threads must be faster
    };

    /// Up to `max_threads`, timed by `clock` (seconds; default: steady_clock).
    ThreadChooser(int max_threads, Settings settings, std::function<double()> clock = {});

    /// Call before each step: the threads the step is to use.
    int before_step();

    /// The threads of the last choice (max_threads until the first).
    int chosen() const { return chosen_; }

    /// Choices made so far.
    int choices() const { return choices_; }

    /// Steps per second measured with all threads and with one, at the last choice.
    double rate_all() const { return rate_all_; }
    double rate_one() const { return rate_one_; }

  private:
    enum class Phase
    {
      warm_up,
      timing_all,
      timing_one,
      chosen
    };
    int                     max_threads_;
    Settings                settings_;
    std::function<double()> clock_;
    Phase                   phase_       = Phase::warm_up;
    double                  phase_start_ = 0;
    int                     steps_       = 0;
    int                     chosen_;
    int                     choices_  = 0;
    double                  rate_all_ = 0, rate_one_ = 0;
  };

  /**
   * The process's thread choice for the DEM kernels: off (the threads OpenMP
   * is given: OMP_NUM_THREADS, a deck's 'threads', omp_set_num_threads) until
   * choose_threads_by_measuring() turns it on, as the executable does where
   * the user fixed no thread count. Simulation::step() asks it before each
   * step and sets OpenMP's thread count to its answer. Turned off, OpenMP
   * gets back the threads it had when the choice began.
   */
  void choose_threads_by_measuring(bool on, ThreadChooser::Settings settings = {});

  /// The process's chooser, null while off; before each step (Simulation::step()).
  ThreadChooser *thread_chooser();
} // namespace dem
