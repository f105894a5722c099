// The one list of contact laws: explicit instantiations, deck choices and the
// parameter reference are all generated from it.
#pragma once

#include <dem/contact/hertz_law.h>
#include <dem/contact/linear_law.h>
#include <dem/contact/rolling_linear_law.h>

#include <string>
#include <tuple>

namespace dem
{
  /// Every contact law the engine is built with. Add a law here and nowhere else.
  using ContactLaws = std::tuple<LinearLaw, HertzLaw, RollingLinearLaw>;

  /// Call f(Law{}) for each law in ContactLaws.
  template <typename F>
  void for_each_contact_law(F &&f)
  {
    std::apply([&](auto... law) { (f(law), ...); }, ContactLaws{});
  }

  /// The law names separated by '|', for deck patterns and messages.
  inline std::string contact_law_names()
  {
    std::string names;
    for_each_contact_law([&](auto law) {
      if (!names.empty())
        names += "|";
      names += decltype(law)::name;
    });
    return names;
  }
} // namespace dem
