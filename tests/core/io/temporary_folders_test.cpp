// The registry of temporary folders removed by a stop signal or a crash
// (gainsched/temporary_folders.hpp): what it removes, what it leaves alone.

#include "gainsched/temporary_folders.hpp"
#include "test_folder.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>

namespace gs {
namespace {

namespace fs = std::filesystem;

class TemporaryFolders : public ::testing::Test {
 protected:
  void SetUp() override { root_ = gs::testing::fresh_test_folder("temporary-folders-test"); }
  void TearDown() override {
    temporary_folders::remove_all();
    fs::remove_all(root_);
  }

  // A folder with files, nested folders and a link to a folder outside it.
  fs::path populated(const std::string& name) const {
    const fs::path folder = root_ / name;
    fs::create_directories(folder / "binaries/linux64/deeper/still");
    std::ofstream(folder / "modelDescription.xml") << "<x/>";
    std::ofstream(folder / "binaries/linux64/model.so") << "binary";
    std::ofstream(folder / "binaries/linux64/deeper/still/file") << "data";
    for (int i = 0; i < 300; ++i)  // more than one getdents64 buffer
      std::ofstream(folder / ("entry-with-a-long-name-" + std::to_string(i))) << i;
    fs::create_directory_symlink(outside(), folder / "link");
    return folder;
  }
  fs::path outside() const {
    const fs::path folder = root_ / "outside";
    if (!fs::exists(folder)) {
      fs::create_directories(folder);
      std::ofstream(folder / "keep") << "kept";
    }
    return folder;
  }

  fs::path root_;
};

TEST_F(TemporaryFolders, RemoveAllRemovesRegisteredFoldersAndNothingElse) {
  const fs::path a = populated("a"), b = populated("b"), kept = populated("kept");
  const std::size_t before = temporary_folders::registered();
  ASSERT_TRUE(temporary_folders::add(a));
  ASSERT_TRUE(temporary_folders::add(b));
  EXPECT_EQ(temporary_folders::registered(), before + 2);
  temporary_folders::remove_all();
  EXPECT_FALSE(fs::exists(a));
  EXPECT_FALSE(fs::exists(b));
  EXPECT_TRUE(fs::exists(kept / "binaries/linux64/model.so"));
  EXPECT_TRUE(fs::exists(outside() / "keep"));  // a link is removed, never followed
  EXPECT_EQ(temporary_folders::registered(), before);
}

TEST_F(TemporaryFolders, AForgottenFolderStays) {
  const fs::path a = populated("a");
  ASSERT_TRUE(temporary_folders::add(a));
  temporary_folders::forget(a);
  temporary_folders::remove_all();
  EXPECT_TRUE(fs::exists(a / "modelDescription.xml"));
}

TEST_F(TemporaryFolders, AForkedChildLeavesItsParentsFolders) {
  const fs::path a = populated("a");
  ASSERT_TRUE(temporary_folders::add(a));
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    temporary_folders::remove_all();
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(fs::exists(a / "modelDescription.xml"));
  temporary_folders::remove_all();
  EXPECT_FALSE(fs::exists(a));
}

TEST_F(TemporaryFolders, AFullTableOrALongPathIsRefused) {
  EXPECT_FALSE(temporary_folders::add(std::string(temporary_folders::kPathBytes, 'x')));
  EXPECT_FALSE(temporary_folders::add(""));
  // Paths made once (GCC 12's -Wrestrict misfires on "f" + std::to_string(i) in a loop).
  std::vector<fs::path> folders;
  for (std::size_t i = 0; i <= temporary_folders::kCapacity; ++i)
    folders.push_back(root_ / fmt::format("f{}", i));
  std::size_t added = 0;
  while (added < folders.size() && temporary_folders::add(folders[added]))
    ++added;
  EXPECT_EQ(temporary_folders::registered(), temporary_folders::kCapacity);
  for (std::size_t i = 0; i < added; ++i)
    temporary_folders::forget(folders[i]);
  EXPECT_EQ(temporary_folders::registered(), temporary_folders::kCapacity - added);
}

}  // namespace
}  // namespace gs
