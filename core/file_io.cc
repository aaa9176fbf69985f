#include "core/file_io.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <ostream>

#include "core/error.h"

namespace skytrack {
namespace fs = std::filesystem;
namespace {

// Writes all of `content` to an open FILE and closes it; returns errno of the first failure
// (0 on success). The FILE is closed in every case.
int WriteAndClose(std::FILE* f, const std::string& content) {
  int err = 0;
  if (!content.empty() && std::fwrite(content.data(), 1, content.size(), f) != content.size())
    err = errno ? errno : EIO;
  if (std::fflush(f) != 0 && err == 0) err = errno ? errno : EIO;
  if (std::ferror(f) && err == 0) err = EIO;
  if (std::fclose(f) != 0 && err == 0) err = errno ? errno : EIO;
  return err;
}

[[noreturn]] void Fail(const std::string& path, const std::string& what, int err) {
  throw InputError(path, what + (err ? std::string(": ") + std::strerror(err) : std::string()));
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::string& content) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (fs::is_directory(st)) throw InputError(path, "cannot write: is a directory");
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    // A device or FIFO: renaming over it would replace it, so write in place.
    errno = 0;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) Fail(path, "cannot open file for writing", errno);
    if (int err = WriteAndClose(f, content)) Fail(path, "cannot write", err);
    return;
  }
  const fs::path target(path);
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec))
    throw InputError(path, "cannot write: folder " + parent.string() + " does not exist");
  const fs::path tmp =
      parent / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()));
  errno = 0;
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) Fail(path, "cannot open file for writing", errno);
  if (int err = WriteAndClose(f, content)) {
    fs::remove(tmp, ec);
    Fail(path, "cannot write", err);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    fs::remove(tmp, ec);
    Fail(path, "cannot write (rename of the temporary file failed)", err);
  }
}

void CheckStreamWritten(std::ostream& out, const std::string& name) {
  out.flush();
  if (!out) throw InputError(name, "cannot write: write failed (disk full or closed output?)");
}

namespace {

// True when `path` leads, through its symbolic links, to a descriptor link of /proc whose target
// is an anonymous pipe ("pipe:[INODE]"): /dev/fd/63 -> /proc/self/fd/63 -> pipe:[123]. Such a
// pipe never waits for a writer when opened (only a named FIFO does).
bool IsOpenAnonymousPipe(const std::string& path) {
  fs::path p(path);
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(p, ec))) return false;
    const fs::path target = fs::read_symlink(p, ec);
    if (ec) return false;
    if (target.native().rfind("pipe:[", 0) == 0) return true;
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
  return false;
}

}  // namespace

void CheckInputFileType(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);  // stat: never opens, never blocks
  if (ec || !fs::exists(st) || fs::is_regular_file(st)) return;
  if (fs::is_directory(st)) throw InputError(path, "cannot read: is a directory (expected a file)");
  if (fs::is_fifo(st)) {
    if (IsOpenAnonymousPipe(path)) return;
    throw InputError(path, "cannot read: is a FIFO (named pipe), not a regular file (a pipe is "
                           "read only when given as <(...) or /dev/stdin)");
  }
  const char* kind = fs::is_character_file(st) ? "a character device"
                     : fs::is_block_file(st)   ? "a block device"
                     : fs::is_socket(st)       ? "a socket"
                                               : nullptr;
  throw InputError(path, kind ? std::string("cannot read: is ") + kind + ", not a regular file"
                              : std::string("cannot read: not a regular file"));
}

void CheckReadableFile(const std::string& path) {
  CheckInputFileType(path);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path, "cannot open file for reading");
  std::fclose(f);
}

void RemoveFileIfPresent(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(path, ec))) return;
  if (fs::is_directory(fs::symlink_status(path, ec)))
    throw InputError(path, "cannot remove: is a directory (expected a file)");
  if (!fs::remove(path, ec) && ec) throw InputError(path, "cannot remove: " + ec.message());
}

}  // namespace skytrack
