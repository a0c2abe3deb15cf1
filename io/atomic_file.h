#pragma once
// Output is written next to its destination under a temporary name, then renamed into place:
// a crash, a full disk or an exception never leaves a half-written file behind.

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace pidloc {

// Calls `write` on a stream to a temporary file beside `path`, flushes it, checks it, and
// renames it to `path`. Creates missing parent folders. Throws DataError on any failure and
// removes the temporary file.
void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write);
void writeFileAtomically(const std::filesystem::path& path, std::string_view contents);

// For writers that only take a path (OpenCV, GDAL): `write` is given a temporary path with the
// same extension; the file it leaves there is renamed to `path`.
void writeThroughTemporary(const std::filesystem::path& path,
                           const std::function<void(const std::filesystem::path&)>& write);

// Outputs that belong together (a metrics JSON and its tables and plots): each is written to a
// temporary file beside its destination (with its extension), and only once every one is written
// are they renamed into place. When one fails, none is renamed, every temporary is removed, and
// the DataError names the file that failed.
struct PendingFile {
  std::filesystem::path path;
  std::function<void(const std::filesystem::path&)> write;  // writes the file at the path given

  static PendingFile text(std::filesystem::path path, std::string contents);
};
void writeFilesAtomically(const std::vector<PendingFile>& files);

// Output folders (`pidloc simulate`, `pidloc run`) are never merged into or overwritten: a
// DataError unless `path` does not exist or is an empty folder, or when the folder beside it
// cannot take the staging folder and the final rename (both are tried). Check early, before long
// work. Staging folders of `path` left by processes that are gone (a killed run) are removed.
void requireNewOrEmptyFolder(const std::filesystem::path& path);
// A staging folder beside `path` (<path>.partial<pid>) for output written over a long run:
// commit() renames it to `path`; destroyed uncommitted (an exception) it is removed. A process
// that dies without unwinding (SIGKILL, a crash) leaves it, with what it had written, until the
// next run into `path` removes it as stale. `path` must be new or empty (checked here).
class StagingFolder {
 public:
  explicit StagingFolder(const std::filesystem::path& path);
  ~StagingFolder();
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;

  const std::filesystem::path& path() const { return staging_; }
  void commit();

 private:
  std::filesystem::path target_, staging_;
  bool committed_ = false;
};
// The same in one call: `write` fills the staging folder, which is renamed to `path` when
// `write` returns and removed if it throws.
void writeFolderAtomically(const std::filesystem::path& path,
                           const std::function<void(const std::filesystem::path&)>& write);

}  // namespace pidloc
