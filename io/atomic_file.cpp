#include "pidloc/io/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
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

PendingFile PendingFile::text(fs::path path, std::string contents) {
  return {std::move(path), [contents = std::move(contents)](const fs::path& at) {
            std::ofstream out(at, std::ios::binary | std::ios::trunc);
            if (!out) throw DataError(at.string(), "", "a writable file", "cannot open");
            out.write(contents.data(), std::streamsize(contents.size()));
            out.flush();
            if (!out) throw DataError(at.string(), "", "a complete write", "a write error");
          }};
}

void writeFilesAtomically(const std::vector<PendingFile>& files) {
  std::vector<fs::path> temporaries;
  auto removeTemporaries = [&] {
    std::error_code ignored;
    for (const fs::path& t : temporaries) fs::remove(t, ignored);
  };
  try {
    for (const PendingFile& file : files) {
      createParent(file.path);
      temporaries.push_back(temporaryPathFor(file.path));
      try {
        file.write(temporaries.back());
      } catch (const DataError&) {
        throw;
      } catch (const std::exception& e) {
        throw DataError(file.path.string(), "", "a written file", e.what());
      }
      std::error_code ec;
      if (!fs::exists(temporaries.back(), ec))
        throw DataError(file.path.string(), "", "a written file", "none");
    }
    for (std::size_t i = 0; i < files.size(); ++i) {
      std::error_code ec;
      fs::rename(temporaries[i], files[i].path, ec);
      if (ec) {
        throw DataError(files[i].path.string(), "", "a file that can be renamed into place",
                        ec.message());
      }
    }
  } catch (...) {
    removeTemporaries();
    throw;
  }
}

namespace {
// Staging folders (<path>.partial<pid>, <path>.probe<pid>) of processes that are gone: left by
// a run that was killed (SIGKILL, a power cut) before it could clean up.
void removeStaleStaging(const fs::path& path) {
  std::error_code ec;
  const std::string prefix = path.filename().string();
  for (const auto& entry : fs::directory_iterator(path.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    for (const std::string tag : {".partial", ".probe"}) {
      if (name.rfind(prefix + tag, 0) != 0) continue;
      const std::string digits = name.substr(prefix.size() + tag.size());
      if (digits.empty() || digits.size() > 9 ||
          digits.find_first_not_of("0123456789") != std::string::npos)
        continue;
      const long pid = std::stol(digits);
      if (pid > 0 && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH) {
        std::error_code ignored;
        fs::remove_all(entry.path(), ignored);
      }
    }
  }
}
}  // namespace

void requireNewOrEmptyFolder(const fs::path& path) {
  std::error_code ec;
  if (fs::exists(path, ec)) {
    if (!fs::is_directory(path, ec))
      throw DataError(path.string(), "", "a new or empty output folder", "a file");
    if (!fs::is_empty(path, ec)) {
      throw DataError(path.string(), "", "a new or empty output folder (nothing is overwritten)",
                      "a folder with other content");
    }
  }
  // The output is staged beside `path` and renamed into place at the end: both are tried now,
  // so that a folder that cannot take it is found before the work, not after.
  const fs::path absolute = fs::absolute(path, ec).lexically_normal();
  const fs::path parent = absolute.parent_path();
  fs::create_directories(parent, ec);
  if (ec)
    throw DataError(parent.string(), "", "a folder the output can be written in", ec.message());
  removeStaleStaging(absolute);
  const fs::path probe = absolute.string() + ".probe" + std::to_string(::getpid());
  fs::create_directory(probe, ec);
  if (ec)
    throw DataError(parent.string(), "", "a folder the output can be written in", ec.message());
  if (fs::exists(absolute)) {
    std::error_code moved;
    fs::remove(probe, ec);
    fs::rename(absolute, probe, moved);
    if (moved) {
      throw DataError(path.string(), "", "an empty output folder that can be replaced",
                      moved.message());
    }
    fs::rename(probe, absolute, ec);
    if (ec) throw DataError(path.string(), "", "an output folder put back in place", ec.message());
  } else {
    fs::remove(probe, ec);
  }
}

StagingFolder::StagingFolder(const fs::path& path)
    : target_(fs::absolute(path).lexically_normal()) {
  requireNewOrEmptyFolder(path);
  staging_ = target_.parent_path() /
             (target_.filename().string() + ".partial" + std::to_string(::getpid()));
  fs::remove_all(staging_);
  fs::create_directories(staging_);
}

StagingFolder::~StagingFolder() {
  if (committed_) return;
  std::error_code ignored;
  fs::remove_all(staging_, ignored);
}

void StagingFolder::commit() {
  std::error_code ec;
  if (fs::exists(target_, ec)) fs::remove(target_);  // empty, checked on creation
  fs::rename(staging_, target_, ec);
  if (ec) {
    throw DataError(target_.string(), "", "a folder that can be renamed into place", ec.message());
  }
  committed_ = true;
}

void writeFolderAtomically(const fs::path& path,
                           const std::function<void(const fs::path&)>& write) {
  StagingFolder staging(path);
  write(staging.path());
  staging.commit();
}

}  // namespace pidloc
