// write_file_atomically and read_file: a file is read back byte for byte, and one that cannot be
// read is a ConfigError naming it and saying why.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/error.hpp"
#include "test_folder.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;
using namespace std::string_literals;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = gs::testing::fresh_test_folder("atomic-file"); }
  void TearDown() override { fs::remove_all(folder_); }
  std::string error_of(const fs::path& file) {
    try {
      (void)read_file(file);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  }
  fs::path folder_;
};

TEST_F(AtomicFileTest, AMissingFileIsAConfigErrorNamingIt) {
  const fs::path file = folder_ / "missing.json";
  EXPECT_EQ(error_of(file), "cannot read '" + file.string() + "': No such file or directory");
}

TEST_F(AtomicFileTest, ADirectoryIsAConfigErrorNamingIt) {
  EXPECT_EQ(error_of(folder_), "cannot read '" + folder_.string() + "': Is a directory");
}

TEST_F(AtomicFileTest, ReadFileReturnsNulBytesAndNoFinalNewlineAsTheyAre) {
  // "\xff" and "end" are two literals: "\xffend" would be one hex escape.
  const std::string contents =
      "a\0b\r\n\0\xff"
      "end"s;
  ASSERT_EQ(contents.size(), 10u);
  const fs::path file = folder_ / "bytes.bin";
  std::ofstream(file, std::ios::binary)
      .write(contents.data(), static_cast<std::streamsize>(contents.size()));
  EXPECT_EQ(read_file(file), contents);
}

TEST_F(AtomicFileTest, ReadsBackWhatWasWrittenAtomicallyAcrossManyReads) {
  // Larger than read_file's buffer, so the whole comes from several reads.
  std::string contents;
  for (int i = 0; i < 200000; ++i)
    contents.push_back(static_cast<char>((i * 7919) % 256));
  const fs::path file = folder_ / "sub" / "large.bin";
  write_file_atomically(file, contents);
  EXPECT_EQ(read_file(file), contents);
  EXPECT_EQ(std::distance(fs::directory_iterator(folder_ / "sub"), fs::directory_iterator()), 1)
      << "the temporary file was left behind";
}

}  // namespace
}  // namespace gs
