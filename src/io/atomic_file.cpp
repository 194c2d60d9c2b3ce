#include "semcage/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace semcage::io {
namespace {

namespace fs = std::filesystem;

std::string reason(int error) { return error != 0 ? std::strerror(error) : "write failed"; }

// The umask, read without changing it (umask(2) sets it too, which races with other threads).
mode_t current_umask() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("Umask:", 0) == 0) return static_cast<mode_t>(std::stoul(line.substr(6), nullptr, 8));
  return 022;
}

// Flushes the file's data to the disk, so that the rename never publishes a file whose content
// is still only in the page cache.
int sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno;
  const int error = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  return error;
}

// Best effort: the rename itself reaches the disk (not every file system can sync a directory).
void sync_directory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

void write_in_place(const std::string& path, const std::function<void(std::ostream&)>& write) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot open for writing (" + reason(errno) + ")");
  write(out);
  out.flush();
  if (!out) throw std::runtime_error(path + ": " + reason(errno));
}

}  // namespace

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  std::error_code ec;
  fs::path target(path);
  if (fs::is_symlink(target, ec)) {
    const fs::path resolved = fs::canonical(target, ec);
    if (!ec) target = resolved;  // a dangling link: the link itself is replaced
  }
  const fs::file_status status = fs::status(target, ec);
  const bool exists = fs::exists(status);
  if (exists && !fs::is_regular_file(status)) return write_in_place(path, write);

  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string tmp = (dir / ("." + target.filename().string() + ".semcage-XXXXXX")).string();
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) throw std::runtime_error(path + ": cannot write in " + dir.string() + " (" + reason(errno) + ")");
  const mode_t mode = exists ? static_cast<mode_t>(status.permissions() & fs::perms::mask)
                             : static_cast<mode_t>(0666 & ~current_umask());
  const int mode_error = ::fchmod(fd, mode) == 0 ? 0 : errno;
  ::close(fd);
  auto fail = [&](const std::string& why) {
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": " + why + (exists ? "; the file there is unchanged" : ""));
  };
  if (mode_error != 0) fail("cannot set the new file's permissions (" + reason(mode_error) + ")");
  try {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail("cannot write " + tmp + " (" + reason(errno) + ")");
    errno = 0;
    write(out);
    out.flush();
    if (!out) fail(reason(errno));
    out.close();
    if (!out) fail(reason(errno));
  } catch (...) {  // the writer's own exception, or fail()'s
    ::unlink(tmp.c_str());
    throw;
  }
  if (const int error = sync_file(tmp); error != 0) fail("cannot flush to the disk (" + reason(error) + ")");
  if (::rename(tmp.c_str(), target.c_str()) != 0) fail("cannot replace it (" + reason(errno) + ")");
  sync_directory(dir);
}

}  // namespace semcage::io
