// Independent runs of a study in child processes, a few at a time.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <functional>
#include <utility>
#include <vector>

namespace studies
{
  /// Wait for a child process to end: its pid and exit code (3 when a
  /// signal ended it); pid -1 when there is no child to wait for.
  std::pair<pid_t, int> wait_for_child();

  /**
   * Run `run_case(k)` for k = 0 .. n-1 and return their exit codes. With
   * `processes` > 1, each in a child process, `processes` at a time, each
   * with its share of the cores (OpenMP threads); a child that ends by a
   * signal counts as exit code 3, and a child dies
   * with this process. Otherwise one after the other in this
   * process. `ended(k)` runs in this process as run k ends (in the order they
   * end).
   */
  std::vector<int> run_in_processes(std::size_t n, std::size_t processes,
                                    const std::function<int(std::size_t)>  &run_case,
                                    const std::function<void(std::size_t)> &ended = {});
} // namespace studies
