// What one core of this machine can do, for the profile of bench/README.md
// ("Where the time goes"), where no hardware counters can be read (a virtual
// machine): the clock rate, from a chain of dependent integer additions (one
// cycle each on current x86-64 cores), and the memory bandwidth of one core,
// reading and copying arrays far larger than the caches, and reading one the
// size of a bed's model data (a few MB). Prints one line of key=value pairs.
//
//   bench_machine_limits [--model-bytes B]
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace
{
  double seconds_since(const std::chrono::steady_clock::time_point t0)
  {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  /// Additions per second of a chain of n dependent additions (best of 5).
  double additions_per_second(const std::uint64_t n)
  {
    double best = 0;
    for (int rep = 0; rep < 5; ++rep)
      {
        std::uint64_t x  = 1;
        const auto    t0 = std::chrono::steady_clock::now();
        for (std::uint64_t i = 0; i < n; i += 8)
          {
#if defined(__x86_64__)
            // Eight additions, each needing the one before: one cycle each.
            asm volatile("add %1, %0\n\tadd %1, %0\n\tadd %1, %0\n\tadd %1, %0\n\t"
                         "add %1, %0\n\tadd %1, %0\n\tadd %1, %0\n\tadd %1, %0"
                         : "+r"(x)
                         : "r"(i));
#else
            for (int k = 0; k < 8; ++k)
              asm volatile("" : "+r"(x));
#endif
          }
        best = std::max(best, double(n) / seconds_since(t0));
        if (x == 42)
          std::puts("");
      }
    return best;
  }

  /// Bytes per second of reading (summing) an array of `bytes`, best of
  /// `reps`: integer sums in eight chains, so that the additions (one cycle)
  /// keep up with any memory.
  double read_bandwidth(const std::size_t bytes, const int reps)
  {
    std::vector<std::uint64_t> a(bytes / sizeof(std::uint64_t), 1);
    double                     best = 0;
    std::uint64_t              sum  = 0;
    for (int rep = 0; rep < reps; ++rep)
      {
        const auto    t0   = std::chrono::steady_clock::now();
        std::uint64_t s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        for (std::size_t i = 0; i + 8 <= a.size(); i += 8)
          for (int k = 0; k < 8; ++k)
            s[k] += a[i + k];
        best = std::max(best, double(bytes) / seconds_since(t0));
        for (int k = 0; k < 8; ++k)
          sum += s[k];
      }
    if (sum == 42)
      std::puts("");
    return best;
  }

  /// Bytes per second moved (read plus written) by copying an array of `bytes`.
  double copy_bandwidth(const std::size_t bytes, const int reps)
  {
    std::vector<char> a(bytes, 1), b(bytes, 0);
    double            best = 0;
    for (int rep = 0; rep < reps; ++rep)
      {
        const auto t0 = std::chrono::steady_clock::now();
        std::memcpy(b.data(), a.data(), bytes);
        best           = std::max(best, 2.0 * double(bytes) / seconds_since(t0));
        a[rep % bytes] = b[(rep * 7) % bytes];
      }
    return best;
  }
} // namespace

int main(int argc, char **argv)
{
  std::size_t model_bytes = 4u << 20;
  for (int i = 1; i + 1 < argc; i += 2)
    if (std::string(argv[i]) == "--model-bytes")
      model_bytes = std::strtoull(argv[i + 1], nullptr, 10);
    else
      {
        std::fprintf(stderr, "bench_machine_limits: unknown option %s\n", argv[i]);
        return 2;
      }
  const double clock = additions_per_second(2'000'000'000ull);
  std::printf("clock_hz=%.4g dram_read_bytes_per_second=%.4g dram_copy_bytes_per_second=%.4g "
              "model_read_bytes=%zu model_read_bytes_per_second=%.4g\n",
              clock, read_bandwidth(std::size_t(1) << 30, 3), copy_bandwidth(std::size_t(1) << 29, 3),
              model_bytes, read_bandwidth(model_bytes, 200));
  return 0;
}
