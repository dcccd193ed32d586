// beckon::files: atomic writes and temp folders.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <sstream>

#include "beckon/files/files.hpp"

namespace beckon::files {
namespace {
namespace fs = std::filesystem;

std::string read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Files, WriteAtomicallyReplacesAndLeavesNoPartialFile) {
  const TempDir dir("beckon-files-test");
  const fs::path file = dir / "rooms.yaml";
  write_atomically(file, "first\n");
  write_atomically(file, "second\n");
  EXPECT_EQ(read(file), "second\n");
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) entries += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(entries, 1u);
}

TEST(Files, AFailedWriteNamesTheFileAndKeepsTheOldOne) {
  const TempDir dir("beckon-files-test");
  const fs::path file = dir / "kept.txt";
  write_atomically(file, "old");
  EXPECT_THROW(write_atomically(dir / "no-such-folder" / "x.txt", "new"), FileError);
  try {
    write_atomically(dir / "no-such-folder" / "x.txt", "new");
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-folder/x.txt"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read(file), "old");
}

TEST(Files, PartialFileIsRemovedUnlessCommitted) {
  const TempDir dir("beckon-files-test");
  fs::path partial;
  {
    PartialFile p(dir / "db.json");
    partial = p.path();
    std::ofstream(partial) << "half";
    EXPECT_TRUE(fs::exists(partial));
  }
  EXPECT_FALSE(fs::exists(partial));
  EXPECT_FALSE(fs::exists(dir / "db.json"));
}

TEST(Files, TempDirIsFreshAndGoesAwayWithItsFiles) {
  fs::path kept, gone;
  {
    TempDir a("beckon-files-test"), b("beckon-files-test");
    EXPECT_NE(a.path(), b.path());
    EXPECT_TRUE(fs::is_empty(a.path()));
    EXPECT_EQ(read(a.write("sub/x.txt", "hello")), "hello");
    gone = a.path();
    kept = b.path();
    b.keep();
  }
  EXPECT_FALSE(fs::exists(gone));
  EXPECT_TRUE(fs::exists(kept));
  fs::remove_all(kept);
}

TEST(FindInFolders, TheFirstFolderThatHoldsTheFile) {
  TempDir a("find-a"), b("find-b");
  b.write("db.json", "{}");
  const std::string folders = (a.path() / "missing").string() + "::" + a.path().string() + ":" + b.path().string();
  EXPECT_EQ(find_in_folders(folders, "db.json"), b.path() / "db.json");
  a.write("db.json", "{}");
  EXPECT_EQ(find_in_folders(folders, "db.json"), a.path() / "db.json");
  EXPECT_FALSE(find_in_folders(folders, "other.json"));
  EXPECT_FALSE(find_in_folders("", "db.json"));
}

}  // namespace
}  // namespace beckon::files
