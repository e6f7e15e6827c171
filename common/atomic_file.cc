#include "common/atomic_file.h"

#include <fcntl.h>
#include <stdio.h>  // renameat2
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/errors.h"

namespace cfid {

namespace {

std::string dir_of(const std::string& path) {
  auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

// Writes `contents` to a fresh temporary next to `path` and returns its name.
std::string write_temporary(const std::string& path, std::string_view contents) {
  std::string tmp = path + ".tmp." + std::to_string(getpid());
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(path + ": cannot create " + tmp + ": " + std::strerror(errno));
  size_t done = 0;
  while (done < contents.size()) {
    ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw IoError(path + ": write failed: " + std::strerror(err));
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    int err = errno;
    ::unlink(tmp.c_str());
    throw IoError(path + ": fsync/close failed: " + std::strerror(err));
  }
  return tmp;
}

void sync_dir(const std::string& path) {
  int dfd = ::open(dir_of(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace

void write_file_atomically(const std::string& path, std::string_view contents) {
  std::string tmp = write_temporary(path, contents);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    int err = errno;
    ::unlink(tmp.c_str());
    throw IoError(path + ": rename failed: " + std::strerror(err));
  }
  sync_dir(path);
}

namespace {

// link(2) refused by the filesystem itself (vfat, some FUSE and network filesystems), not by
// the name: another way to a no-overwrite rename is tried.
bool link_unsupported(int err) {
  return err == EPERM || err == ENOTSUP || err == EOPNOTSUPP || err == ENOSYS || err == EMLINK ||
         err == EINVAL;
}

}  // namespace

void write_new_file_atomically(const std::string& path, std::string_view contents) {
  std::string tmp = write_temporary(path, contents);
  // link(2) fails with EEXIST instead of replacing: an earlier file is never overwritten.
  int rc = ::link(tmp.c_str(), path.c_str());
  int err = errno;
  if (rc != 0 && link_unsupported(err)) {
    // renameat2(RENAME_NOREPLACE): atomic and no overwrite, where the filesystem has it.
    rc = ::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, path.c_str(), RENAME_NOREPLACE);
    err = errno;
    if (rc != 0 && (err == EINVAL || err == ENOSYS || err == ENOTSUP || err == EOPNOTSUPP)) {
      // Neither: the name is taken with O_EXCL (EEXIST if it exists), then the temporary
      // renamed over that empty placeholder of our own.
      const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
      err = errno;
      rc = fd < 0 ? -1 : 0;
      if (fd >= 0) {
        ::close(fd);
        rc = ::rename(tmp.c_str(), path.c_str());
        err = errno;
        if (rc != 0) ::unlink(path.c_str());
      }
    }
  }
  ::unlink(tmp.c_str());  // after link(2); gone already after a rename
  if (rc != 0) {
    if (err == EEXIST) throw IoError(path + ": exists already; not overwriting it");
    throw IoError(path + ": cannot create: " + std::strerror(err));
  }
  sync_dir(path);
}

std::string read_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open " + what);
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path + ": read failed");
  return ss.str();
}

}  // namespace cfid
