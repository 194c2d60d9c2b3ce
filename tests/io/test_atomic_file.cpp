// No write destroys the user's previous file: every writer goes through write_file_atomically,
// and a failure at any point -- the writer throwing, the disk filling up, a folder that cannot be
// written -- leaves the old file as it was and no temporary file beside it.

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <functional>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "semcage/io/annotations_io.h"
#include "semcage/io/atomic_file.h"
#include "semcage/io/mesh_io.h"
#include "semcage/io/session_file.h"
#include "semcage/io/weights_io.h"

namespace fs = std::filesystem;
using namespace semcage;

namespace {

struct Folder {
  fs::path path;
  explicit Folder(const std::string& name)
      : path(fs::temp_directory_path() / (name + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~Folder() {
    std::error_code ec;
    fs::permissions(path, fs::perms::owner_all, ec);
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
  std::size_t entries() const { return static_cast<std::size_t>(std::distance(fs::directory_iterator(path), {})); }
};

std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void put(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// A mesh whose binary PLY is about 3 MB: far more than the file size limit the tests set.
Mesh big_mesh() {
  Mesh m;
  const int n = 100000;
  m.V.resize(n, 3);
  m.F.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    m.V.row(i) << i, 0.5 * i, 0.25 * i;
    m.F.row(i) << i, (i + 1) % n, (i + 2) % n;
  }
  return m;
}

// Runs `body` in a child process whose files may not grow past `limit` bytes (what a full disk
// does to a write halfway: the write fails), and returns the child's exit status.
int with_file_size_limit(rlim_t limit, const std::function<int()>& body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);  // the write fails with EFBIG instead of killing the process
    const rlimit r{limit, limit};
    ::setrlimit(RLIMIT_FSIZE, &r);
    ::_exit(body());
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100 + WTERMSIG(status);
}

}  // namespace

TEST(AtomicFile, WritesANewFileWithTheUsualPermissions) {
  Folder dir("semcage-atomic-new");
  io::write_file_atomically(dir.file("a.txt"), [](std::ostream& out) { out << "hello\n"; });
  EXPECT_EQ(contents(dir.file("a.txt")), "hello\n");
  put(dir.file("plain.txt"), "x");  // the permissions any new file gets here
  EXPECT_EQ(fs::status(dir.file("a.txt")).permissions(), fs::status(dir.file("plain.txt")).permissions());
  EXPECT_EQ(dir.entries(), 2u) << "no temporary file left";
}

TEST(AtomicFile, AReplacedFileKeepsItsPermissions) {
  Folder dir("semcage-atomic-mode");
  put(dir.file("a.txt"), "old");
  fs::permissions(dir.file("a.txt"), fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  io::write_file_atomically(dir.file("a.txt"), [](std::ostream& out) { out << "new"; });
  EXPECT_EQ(contents(dir.file("a.txt")), "new");
  EXPECT_EQ(fs::status(dir.file("a.txt")).permissions(),
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
}

TEST(AtomicFile, AWriterThatThrowsHalfwayLeavesTheOldFile) {
  Folder dir("semcage-atomic-throw");
  put(dir.file("a.obj"), "the user's work");
  EXPECT_THROW(io::write_file_atomically(dir.file("a.obj"),
                                         [](std::ostream& out) {
                                           out << std::string(100000, 'v');
                                           throw std::logic_error("halfway");
                                         }),
               std::logic_error);
  EXPECT_EQ(contents(dir.file("a.obj")), "the user's work");
  EXPECT_EQ(dir.entries(), 1u) << "no temporary file left";
}

// The disk fills up halfway through each writer: the old file is intact, the error says why.
TEST(AtomicFile, AFullDiskLeavesEveryWritersOldFile) {
  Folder dir("semcage-atomic-full");
  const Mesh mesh = big_mesh();
  for (const std::string name : {"m.ply", "m.obj", "m.off", "w.coord", "w.scw", "a.triant", "s.semcage"}) {
    SCOPED_TRACE(name);
    const std::string path = dir.file(name);
    put(path, "the user's work");
    const int status = with_file_size_limit(64 * 1024, [&] {
      try {
        const std::string ext = fs::path(name).extension().string();
        if (ext == ".coord" || ext == ".scw") {
          io::WeightsData w;
          w.W = WeightMatrix(Eigen::MatrixXd(Eigen::MatrixXd::Constant(mesh.num_vertices(), 4, 0.25)));
          w.coordinate_name = "mean value coordinates";
          Mesh cage;
          cage.V = MatrixX3d::Zero(4, 3);
          cage.F.resize(4, 3);
          cage.F << 0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2;
          io::save_weights(path, w, mesh, cage);
        } else if (ext == ".triant") {
          AnnotationFile a;
          Annotation part;
          part.tag = "everything";
          for (int f = 0; f < mesh.num_faces(); ++f) part.triangles.push_back(f);
          a.annotations.push_back(part);
          io::write_annotations(path, a, mesh.num_faces());
        } else if (ext == ".semcage") {
          io::SessionFile s;
          s.paths.mesh = "m.obj";
          s.paths.cage = "c.obj";
          for (int k = 0; k < 10; ++k) s.history.push_back({"translate 0 0 " + std::to_string(k), mesh.V, 0});
          io::write_session(path, s);
        } else {
          io::write_mesh(path, mesh);
        }
      } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        const bool names_it = what.find(path) != std::string::npos && what.find("File too large") != std::string::npos;
        return names_it ? 0 : 2;
      }
      return 1;  // written in full: the limit did not bite
    });
    EXPECT_EQ(status, 0) << "0: refused naming the file and the reason; 1: no error; 2: another message";
    EXPECT_EQ(contents(path), "the user's work");
  }
  EXPECT_EQ(dir.entries(), 7u) << "no temporary file left";
}

// A folder the user may not write in: the save is refused, naming the file; nothing changes.
// As root (CI), permissions do not stop writes, so the attempt runs as an unprivileged user.
TEST(AtomicFile, AReadOnlyFolderIsRefusedAndTheOldFileKept) {
  Folder dir("semcage-atomic-readonly");
  const std::string path = dir.file("m.obj");
  put(path, "the user's work");
  fs::permissions(dir.path, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::geteuid() == 0 && ::setuid(65534) != 0) ::_exit(3);  // nobody
    try {
      io::write_mesh(path, big_mesh());
    } catch (const std::runtime_error& e) {
      ::_exit(std::string(e.what()).find(path) != std::string::npos ? 0 : 2);
    }
    ::_exit(1);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "0: refused naming the file; 1: written; 2: another message; 3: no setuid";
  EXPECT_EQ(contents(path), "the user's work");
  EXPECT_EQ(dir.entries(), 1u);
}

// A link is followed, not replaced; a device such as /dev/null is written, never replaced.
TEST(AtomicFile, LinksAndDevicesStayWhatTheyAre) {
  Folder dir("semcage-atomic-link");
  put(dir.file("real.txt"), "old");
  fs::create_symlink(dir.file("real.txt"), dir.file("link.txt"));
  io::write_file_atomically(dir.file("link.txt"), [](std::ostream& out) { out << "new"; });
  EXPECT_TRUE(fs::is_symlink(dir.file("link.txt")));
  EXPECT_EQ(contents(dir.file("real.txt")), "new");

  io::write_file_atomically("/dev/null", [](std::ostream& out) { out << "nothing"; });
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

TEST(AtomicFile, AFolderThatDoesNotExistIsNamed) {
  try {
    io::write_file_atomically("/nonexistent-semcage-folder/m.obj", [](std::ostream& out) { out << "x"; });
    FAIL() << "written";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-semcage-folder/m.obj"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos) << e.what();
  }
}
