// What the coupler's tests share.
#pragma once

#include <stdexcept>
#include <string>

namespace coupling_test
{
  /// The message of the std::invalid_argument that f() throws ("" if none).
  template <typename F>
  std::string error_of(F &&f)
  {
    try
      {
        f();
      }
    catch (const std::invalid_argument &e)
      {
        return e.what();
      }
    return "";
  }
} // namespace coupling_test
