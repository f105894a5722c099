#include <dem/contact/contact_laws.h>
#include <dem/contact/force_model.h>
#include <dem/contact/force_model_variants.h>
#include <dem/core/deterministic_reduction.h>
#include <dem/core/thread_shares.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#ifdef DEMFEM_NATIVE_KERNELS
// A build for the processor it was made on (DEMFEM_NATIVE): the kernels once
// more, compiled with this file's -march=native.
namespace dem
{
  namespace
  {
    namespace native
    {
#include <dem/contact/force_model_kernels.h>
    } // namespace native
  }   // namespace
} // namespace dem
#endif

namespace dem
{
  namespace
  {
    struct KernelVariant
    {
      const char *name;
      bool (*supported)();
      std::unique_ptr<ForceModel<2>> (*make_2d)(const std::string &, const std::vector<Material> &);
      std::unique_ptr<ForceModel<3>> (*make_3d)(const std::string &, const std::vector<Material> &);
    };

    bool always() { return true; }

    bool has_avx2()
    {
#if defined(__x86_64__) && defined(__GNUC__)
      __builtin_cpu_init();
      return kernel_variants::wide_copies_built() && __builtin_cpu_supports("avx2") &&
             __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") &&
             __builtin_cpu_supports("bmi2") && __builtin_cpu_supports("popcnt");
#else
      return false;
#endif
    }

    bool has_avx512()
    {
#if defined(__x86_64__) && defined(__GNUC__)
      __builtin_cpu_init();
      return has_avx2() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") &&
             __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512dq");
#else
      return false;
#endif
    }

    /// Fastest first.
    const std::vector<KernelVariant> &all_variants()
    {
      static const std::vector<KernelVariant> v = {
#ifdef DEMFEM_NATIVE_KERNELS
          {"native", always, native::make_model<2>, native::make_model<3>},
#endif
          {"avx512", has_avx512, kernel_variants::make_avx512<2>, kernel_variants::make_avx512<3>},
          {"avx2", has_avx2, kernel_variants::make_avx2<2>, kernel_variants::make_avx2<3>},
          {"baseline", always, kernel_variants::make_baseline<2>, kernel_variants::make_baseline<3>},
      };
      return v;
    }

    std::string variant_names()
    {
      std::string s;
      for (const auto &v : all_variants())
        s += (s.empty() ? "" : ", ") + std::string(v.name) +
             (v.supported() ? "" : " (not on this processor)");
      return s;
    }

    /// The index into all_variants() in use; -1: not chosen yet.
    std::atomic<int> chosen{-1};

    int find_variant(const std::string &name, const std::string &where)
    {
      const auto &all = all_variants();
      for (std::size_t i = 0; i < all.size(); ++i)
        if (name == all[i].name)
          {
            if (!all[i].supported())
              throw std::invalid_argument(
                  where + ": the kernels '" + name +
                  "' need instructions this processor does not have (kernels: " + variant_names() + ")");
            return static_cast<int>(i);
          }
      throw std::invalid_argument(where + ": unknown kernels '" + name + "' (expected one of " +
                                  variant_names() + ")");
    }

    const KernelVariant &current_variant()
    {
      int i = chosen.load();
      if (i < 0)
        {
          const char *env = std::getenv("DEMFEM_KERNELS");
          if (env && *env)
            i = find_variant(env, "environment variable DEMFEM_KERNELS");
          else
            {
              const auto &all = all_variants();
              i               = 0;
              while (!all[i].supported())
                ++i;
            }
          // (A choice made meanwhile by set_kernel_variant() stands.)
          int unset = -1;
          if (!chosen.compare_exchange_strong(unset, i))
            i = unset;
        }
      return all_variants()[i];
    }
  } // namespace

  std::vector<std::string> kernel_variants_available()
  {
    std::vector<std::string> names;
    for (const auto &v : all_variants())
      if (v.supported())
        names.emplace_back(v.name);
    return names;
  }

  std::string kernel_variant() { return current_variant().name; }

  void set_kernel_variant(const std::string &name)
  {
    if (name.empty())
      {
        chosen.store(-1);
        current_variant();
        return;
      }
    chosen.store(find_variant(name, "set_kernel_variant"));
  }

  template <int dim>
  std::unique_ptr<ForceModel<dim>> make_force_model(const std::string           &law,
                                                    const std::vector<Material> &materials)
  {
    const auto                      &v = current_variant();
    std::unique_ptr<ForceModel<dim>> model;
    if constexpr (dim == 2)
      model = v.make_2d(law, materials);
    else
      model = v.make_3d(law, materials);
    if (!model)
      throw std::invalid_argument("unknown contact law '" + law + "' (expected one of " +
                                  contact_law_names() + ")");
    return model;
  }

  template std::unique_ptr<ForceModel<2>> make_force_model<2>(const std::string &,
                                                              const std::vector<Material> &);
  template std::unique_ptr<ForceModel<3>> make_force_model<3>(const std::string &,
                                                              const std::vector<Material> &);
} // namespace dem
