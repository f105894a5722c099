// Arrays that are refilled at each neighbour-list rebuild.
#pragma once

#include <cstddef>
#include <vector>

namespace dem
{
  /**
   * Size `v` to n elements whose values the caller then writes. An array
   * that must grow gets exactly n places, without its old values copied
   * (std::vector::resize would copy them and give it twice its size).
   */
  template <typename T>
  void resize_for_overwrite(std::vector<T> &v, const std::size_t n)
  {
    if (n > v.capacity())
      {
        std::vector<T>().swap(v);
        v.reserve(n);
      }
    v.resize(n);
  }
} // namespace dem
