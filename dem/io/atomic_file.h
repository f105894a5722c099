// Writing files so that a reader (or a restarted run) never sees half of one.
//
// The content goes to a temporary file next to the target, is flushed to the
// disk (fsync), and is then renamed over the target. rename() within one file
// system is atomic on POSIX: the target holds either the old or the new content.
#pragma once

#include <cstddef>
#include <string>

namespace dem::io
{
  /// Create the missing parent directories of `path` (nothing if it has none).
  /// Throws std::runtime_error naming the directory if that fails.
  void create_parent_directories(const std::string &path);

  /// The temporary name used while `path` is being written:
  /// `path + ".tmp.<pid>"`, in the same directory (so the rename stays on one
  /// file system and two processes never share a temporary).
  std::string temporary_path_for(const std::string &path);

  /// Flush the finished temporary file `tmp` to the disk and rename it over
  /// `path`. Throws std::runtime_error naming both paths if that fails; the
  /// temporary is removed in that case.
  void commit_temporary(const std::string &tmp, const std::string &path);

  /// Replace the content of `path` by `content` atomically: write to
  /// temporary_path_for(path), fsync, rename over `path`. Missing parent
  /// directories are created. Throws std::runtime_error naming the path and the
  /// step that failed; `path` is then left as it was.
  void write_file_atomically(const std::string &path, const std::string &content);

  /// Remove the temporaries (`*.tmp.<pid>`) that runs killed while writing left
  /// in `directory` and its sub-folders: those of processes no longer running.
  /// Returns how many were removed; a missing directory removes none.
  std::size_t remove_stale_temporaries(const std::string &directory);
} // namespace dem::io
