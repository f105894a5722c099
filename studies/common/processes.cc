#include <studies/common/processes.h>

#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <omp.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>

namespace studies
{
  std::pair<pid_t, int> wait_for_child()
  {
    int         status = 0;
    const pid_t pid    = ::waitpid(-1, &status, 0);
    return {pid, WIFEXITED(status) ? WEXITSTATUS(status) : 3};
  }

  std::vector<int> run_in_processes(const std::size_t n, const std::size_t processes,
                                    const std::function<int(std::size_t)>  &run_case,
                                    const std::function<void(std::size_t)> &ended)
  {
    std::vector<int> codes(n, 0);
    if (processes <= 1)
      {
        for (std::size_t k = 0; k < n; ++k)
          {
            codes[k] = run_case(k);
            if (ended)
              ended(k);
          }
        return codes;
      }
    std::cout.flush();
    std::cerr.flush();
    std::map<pid_t, std::size_t> running;
    auto                         wait_one = [&] {
      const auto [pid, code] = wait_for_child();
      const auto it          = running.find(pid);
      if (it == running.end())
        return;
      const std::size_t k = it->second;
      codes[k]            = code;
      running.erase(it);
      if (ended)
        ended(k);
    };
    for (std::size_t k = 0; k < n; ++k)
      {
        while (running.size() >= processes)
          wait_one();
        const pid_t parent = ::getpid();
        const pid_t pid    = ::fork();
        if (pid < 0)
          throw std::runtime_error("no process could be started for run " + std::to_string(k + 1));
        if (pid == 0)
          {
            // A run dies with its parent: a killed study leaves no run behind.
            ::prctl(PR_SET_PDEATHSIG, SIGKILL);
            if (::getppid() != parent)
              std::_Exit(3);
            omp_set_num_threads(std::max(1, omp_get_num_procs() / static_cast<int>(processes)));
            int code = 3;
            try
              {
                code = run_case(k);
              }
            catch (const std::exception &e)
              {
                std::cerr << "demfem: run " << k + 1 << ": " << e.what() << "\n";
              }
            std::cout.flush();
            std::cerr.flush();
            std::_Exit(code);
          }
        running[pid] = k;
      }
    while (!running.empty())
      wait_one();
    return codes;
  }
} // namespace studies
