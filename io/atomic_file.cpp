#include "pidloc/io/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <fstream>

#include "pidloc/io/data_error.h"

namespace pidloc {
namespace fs = std::filesystem;
namespace {
fs::path temporaryPathFor(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  const std::string tag = ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  return path.parent_path() / (path.stem().string() + tag + path.extension().string());
}

void createParent(const fs::path& path) {
  std::error_code ec;
  if (!path.parent_path().empty()) fs::create_directories(path.parent_path(), ec);
  if (ec) throw DataError(path.parent_path().string(), "", "a writable folder", ec.message());
}
}  // namespace

void writeThroughTemporary(const fs::path& path,
                           const std::function<void(const fs::path&)>& write) {
  createParent(path);
  const fs::path temporary = temporaryPathFor(path);
  try {
    write(temporary);
    std::error_code ec;
    if (!fs::exists(temporary, ec)) throw DataError(path.string(), "", "a written file", "none");
    fs::rename(temporary, path, ec);
    if (ec)
      throw DataError(path.string(), "", "a file that can be renamed into place", ec.message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
}

void writeFileAtomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  writeThroughTemporary(path, [&](const fs::path& temporary) {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw DataError(temporary.string(), "", "a writable file", "cannot open");
    write(out);
    out.flush();
    if (!out) throw DataError(path.string(), "", "a complete write", "a write error (disk full?)");
  });
}

void writeFileAtomically(const fs::path& path, std::string_view contents) {
  writeFileAtomically(path,
                      [&](std::ostream& out) { out.write(contents.data(), contents.size()); });
}

void requireNewOrEmptyFolder(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return;
  if (!fs::is_directory(path, ec))
    throw DataError(path.string(), "", "a new or empty output folder", "a file");
  if (!fs::is_empty(path, ec)) {
    throw DataError(path.string(), "", "a new or empty output folder (nothing is overwritten)",
                    "a folder with other content");
  }
}

void writeFolderAtomically(const fs::path& path,
                           const std::function<void(const fs::path&)>& write) {
  requireNewOrEmptyFolder(path);
  const fs::path target = fs::absolute(path).lexically_normal();
  const fs::path staging =
      target.parent_path() / (target.filename().string() + ".partial" + std::to_string(::getpid()));
  fs::remove_all(staging);
  fs::create_directories(staging);
  try {
    write(staging);
    std::error_code ec;
    if (fs::exists(target, ec)) fs::remove(target);  // empty, checked above
    fs::rename(staging, target, ec);
    if (ec) {
      throw DataError(target.string(), "", "a folder that can be renamed into place", ec.message());
    }
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    throw;
  }
}

}  // namespace pidloc
