// Every test process writes under a temporary folder of its own,
// $TMPDIR/demfem-tests-PID (TMPDIR or /tmp), so that two test runs at once
// (two ctest invocations, two checkouts) never share a file. The folder is
// removed when every test of the process passed; a failure leaves it for
// inspection, and its path is printed.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

namespace
{
  namespace fs = std::filesystem;

  std::string make_own_temporary_directory()
  {
    const char     *given = std::getenv("TMPDIR");
    const fs::path  base  = given && *given ? fs::path(given) : fs::path("/tmp");
    const fs::path  own   = base / ("demfem-tests-" + std::to_string(::getpid()));
    std::error_code ec;
    fs::remove_all(own, ec); // a folder of an earlier process of the same number
    fs::create_directories(own, ec);
    if (ec)
      return "";
    ::setenv("TMPDIR", own.c_str(), 1);
    return own.string();
  }

  class OwnTemporaryDirectory : public ::testing::Environment
  {
  public:
    explicit OwnTemporaryDirectory(std::string folder) : folder_(std::move(folder)) {}

    void TearDown() override
    {
      if (folder_.empty())
        return;
      if (::testing::UnitTest::GetInstance()->Passed())
        {
          std::error_code ec;
          fs::remove_all(folder_, ec);
        }
      else
        std::cout << "test files kept in " << folder_ << "\n";
    }

  private:
    std::string folder_;
  };

  const auto *const registered = ::testing::AddGlobalTestEnvironment(
      new OwnTemporaryDirectory(make_own_temporary_directory()));
} // namespace
