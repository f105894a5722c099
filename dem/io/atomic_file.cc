#include <dem/io/atomic_file.h>

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace dem::io
{
  namespace
  {
    /// The text of the current errno.
    std::string errno_text() { return std::error_code(errno, std::generic_category()).message(); }

    [[noreturn]] void fail(const std::string &what, const std::string &path, const std::string &why)
    {
      throw std::runtime_error("demfem io: " + what + " failed for '" + path + "': " + why);
    }

    /// Close a file descriptor once (on Linux it is released even when close
    /// reports EINTR, so it is never retried); true on success.
    bool close_fd(const int fd) { return ::close(fd) == 0; }

    /// Remove a file, ignoring errors (used for clean-up on failure).
    void remove_quietly(const std::string &path)
    {
      std::error_code ec;
      std::filesystem::remove(path, ec);
    }

    /// fsync the directory holding `path` so that the rename is durable.
    /// Best effort: some file systems refuse to fsync a directory.
    void sync_parent_directory(const std::string &path)
    {
      std::filesystem::path parent = std::filesystem::path(path).parent_path();
      if (parent.empty())
        parent = ".";
      const int fd = ::open(parent.c_str(), O_RDONLY | O_DIRECTORY);
      if (fd < 0)
        return;
      (void)::fsync(fd);
      (void)::close(fd);
    }

    /// rename(tmp, path) with a clear error; removes tmp on failure.
    void rename_into_place(const std::string &tmp, const std::string &path)
    {
      if (std::rename(tmp.c_str(), path.c_str()) != 0)
        {
          const std::string why = errno_text();
          remove_quietly(tmp);
          fail("renaming temporary '" + tmp + "' over the target", path, why);
        }
      sync_parent_directory(path);
    }
  } // namespace

  void create_parent_directories(const std::string &path)
  {
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (parent.empty())
      return;
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec)
      fail("creating directory '" + parent.string() + "'", path, ec.message());
  }

  std::string temporary_path_for(const std::string &path)
  {
    return path + ".tmp." + std::to_string(static_cast<long long>(::getpid()));
  }

  void commit_temporary(const std::string &tmp, const std::string &path)
  {
    const int fd = ::open(tmp.c_str(), O_RDONLY);
    if (fd < 0)
      {
        const std::string why = errno_text();
        remove_quietly(tmp);
        fail("opening temporary '" + tmp + "' to flush it", path, why);
      }
    if (::fsync(fd) != 0)
      {
        const std::string why = errno_text();
        (void)close_fd(fd);
        remove_quietly(tmp);
        fail("fsync of temporary '" + tmp + "'", path, why);
      }
    if (!close_fd(fd))
      {
        const std::string why = errno_text();
        remove_quietly(tmp);
        fail("closing temporary '" + tmp + "'", path, why);
      }
    rename_into_place(tmp, path);
  }

  void write_file_atomically(const std::string &path, const std::string &content)
  {
    if (path.empty())
      throw std::runtime_error("demfem io: write_file_atomically called with an empty path");
    create_parent_directories(path);

    const std::string tmp = temporary_path_for(path);
    const int         fd  = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0)
      fail("creating temporary '" + tmp + "'", path, errno_text());

    const char *data      = content.data();
    std::size_t remaining = content.size();
    while (remaining > 0)
      {
        const ssize_t written = ::write(fd, data, remaining);
        if (written < 0)
          {
            if (errno == EINTR)
              continue;
            const std::string why = errno_text();
            (void)close_fd(fd);
            remove_quietly(tmp);
            fail("writing temporary '" + tmp + "'", path, why);
          }
        data += written;
        remaining -= static_cast<std::size_t>(written);
      }

    if (::fsync(fd) != 0)
      {
        const std::string why = errno_text();
        (void)close_fd(fd);
        remove_quietly(tmp);
        fail("fsync of temporary '" + tmp + "'", path, why);
      }
    if (!close_fd(fd))
      {
        const std::string why = errno_text();
        remove_quietly(tmp);
        fail("closing temporary '" + tmp + "'", path, why);
      }
    rename_into_place(tmp, path);
  }

  std::size_t remove_stale_temporaries(const std::string &directory)
  {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (directory.empty() || !fs::is_directory(directory, ec))
      return 0;
    std::size_t removed = 0;
    for (auto it = fs::recursive_directory_iterator(directory, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
      {
        if (!it->is_regular_file(ec))
          continue;
        const std::string name = it->path().filename().string();
        const auto        mark = name.rfind(".tmp.");
        if (mark == std::string::npos || mark + 5 >= name.size() ||
            name.find_first_not_of("0123456789", mark + 5) != std::string::npos)
          continue;
        const long long pid = std::stoll(name.substr(mark + 5));
        // kill(pid, 0) fails with ESRCH when no such process runs.
        const bool alive = pid > 0 && pid <= 0x7fffffff &&
                           (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
        if (!alive && fs::remove(it->path(), ec))
          ++removed;
      }
    return removed;
  }
} // namespace dem::io
