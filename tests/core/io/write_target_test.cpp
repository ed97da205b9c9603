// The guard every writer goes through (check_write_target, via write_file_atomically,
// rename_into_place and create_folder): a name that exists and is not what the writer expects
// (a device, a FIFO, a socket, a folder where a file goes, a symbolic link where a file goes) is
// refused with a ConfigError naming the path and what it is, and is left as it was.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/error.hpp"
#include "test_folder.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class WriteTargetTest : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = gs::testing::fresh_test_folder("write-target"); }
  void TearDown() override { fs::remove_all(folder_); }

  /// The ConfigError's message of `write`, or "no error".
  static std::string refusal(const std::function<void()>& write) {
    try {
      write();
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  }
  /// The names in the test's folder other than `except`: no temporary may be left behind.
  std::size_t entries() const {
    return static_cast<std::size_t>(
        std::distance(fs::directory_iterator(folder_), fs::directory_iterator()));
  }

  fs::path folder_;
};

TEST_F(WriteTargetTest, ACharacterDeviceIsRefusedAndKept) {
  const fs::path device = folder_ / "null_copy";
  if (::mknod(device.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0)
    GTEST_SKIP() << "mknod needs root: " << std::strerror(errno);
  EXPECT_EQ(refusal([&] { write_file_atomically(device, "x"); }),
            "cannot write '" + device.string() +
                "': it is a character device, not a regular file (a writer replaces only a "
                "regular file and writes only into a folder; choose another name or remove it)");
  EXPECT_TRUE(fs::is_character_file(fs::symlink_status(device)));
  EXPECT_EQ(entries(), 1u);
}

TEST_F(WriteTargetTest, AFifoIsRefusedAndKept) {
  const fs::path fifo = folder_ / "ck.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  EXPECT_THAT(refusal([&] { write_file_atomically(fifo, "x"); }),
              HasSubstr("cannot write '" + fifo.string() +
                        "': it is a FIFO (named pipe), not a regular file"));
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_EQ(entries(), 1u);
}

TEST_F(WriteTargetTest, ASocketIsRefused) {
  const fs::path socket_file = folder_ / "s.sock";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  ASSERT_LT(socket_file.string().size(), sizeof(address.sun_path));
  std::strcpy(address.sun_path, socket_file.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0);
  EXPECT_THAT(refusal([&] { write_file_atomically(socket_file, "x"); }),
              HasSubstr("': it is a socket, not a regular file"));
  ::close(fd);
}

TEST_F(WriteTargetTest, AFolderWhereAFileGoesIsRefusedAndNothingIsWrittenBesideIt) {
  const fs::path folder = folder_ / "ck.dir";
  fs::create_directory(folder);
  EXPECT_THAT(
      refusal([&] { write_file_atomically(folder, "x"); }),
      HasSubstr("cannot write '" + folder.string() + "': it is a folder, not a regular file"));
  EXPECT_TRUE(fs::is_directory(folder));
  EXPECT_TRUE(fs::is_empty(folder));
  EXPECT_EQ(entries(), 1u);  // no temporary beside it
}

TEST_F(WriteTargetTest, ASymbolicLinkWhereAFileGoesIsRefusedAndItsTargetKept) {
  const fs::path target = folder_ / "precious.txt";
  std::ofstream(target) << "keep";
  const fs::path link = folder_ / "policy.json";
  fs::create_symlink(target, link);
  EXPECT_THAT(refusal([&] { write_file_atomically(link, "x"); }),
              HasSubstr("cannot write '" + link.string() + "': it is a symbolic link (to '" +
                        target.string() + "', a regular file), not a regular file"));
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(read_file(target), "keep");
  // A dangling link too: writing through it would create a file wherever it points.
  const fs::path dangling = folder_ / "dangling";
  fs::create_symlink(folder_ / "nowhere", dangling);
  EXPECT_THAT(refusal([&] { write_file_atomically(dangling, "x"); }),
              HasSubstr("it is a symbolic link (to '" + (folder_ / "nowhere").string() +
                        "', which does not exist), not a regular file"));
  EXPECT_FALSE(fs::exists(folder_ / "nowhere"));
}

TEST_F(WriteTargetTest, ARegularFileIsReplacedAndANewNameCreated) {
  const fs::path file = folder_ / "sub" / "summary.json";
  write_file_atomically(file, "one");
  write_file_atomically(file, "two");
  EXPECT_EQ(read_file(file), "two");
}

TEST_F(WriteTargetTest, RenameIntoPlaceRefusesAFifoAndRemovesTheTemporary) {
  const fs::path fifo = folder_ / "figure.png";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const fs::path temporary = temporary_sibling(fifo);
  std::ofstream(temporary) << "drawn";
  EXPECT_THAT(refusal([&] { rename_into_place(temporary, fifo); }),
              HasSubstr("': it is a FIFO (named pipe), not a regular file"));
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_FALSE(fs::exists(temporary));
}

TEST_F(WriteTargetTest, AFolderIsRefusedWhereAFileOrFifoIs) {
  const fs::path file = folder_ / "out";
  std::ofstream(file) << "x";
  EXPECT_THAT(
      refusal([&] { create_folder(file); }),
      HasSubstr("cannot write '" + file.string() + "': it is a regular file, not a folder"));
  // A parent that is a file: the parent is named.
  EXPECT_THAT(
      refusal([&] { create_folder(file / "deeper"); }),
      HasSubstr("cannot write '" + file.string() + "': it is a regular file, not a folder"));
  EXPECT_THAT(
      refusal([&] { write_file_atomically(file / "summary.json", "x"); }),
      HasSubstr("cannot write '" + file.string() + "': it is a regular file, not a folder"));
  const fs::path fifo = folder_ / "out.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  EXPECT_THAT(refusal([&] { create_folder(fifo); }),
              HasSubstr("': it is a FIFO (named pipe), not a folder"));
}

TEST_F(WriteTargetTest, ASymbolicLinkToAFolderIsThatFolder) {
  const fs::path real = folder_ / "scratch";
  fs::create_directory(real);
  const fs::path link = folder_ / "out";
  fs::create_directory_symlink(real, link);
  EXPECT_FALSE(create_folder(link));
  write_file_atomically(link / "summary.json", "x");
  EXPECT_EQ(read_file(real / "summary.json"), "x");
  // A link to a file is no folder.
  const fs::path file_link = folder_ / "file-link";
  std::ofstream(folder_ / "file") << "x";
  fs::create_symlink(folder_ / "file", file_link);
  EXPECT_THAT(refusal([&] { create_folder(file_link); }),
              HasSubstr("': it is a symbolic link (to '" + (folder_ / "file").string() +
                        "', a regular file), not a folder"));
}

}  // namespace
}  // namespace gs
