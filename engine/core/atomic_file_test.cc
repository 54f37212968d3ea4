#include "engine/core/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/core/error.h"

namespace skywatch {
namespace {

namespace fs = std::filesystem;

TEST(AtomicFile, FailedWriterLeavesPreviousContent) {
  const fs::path dir = fs::temp_directory_path() / "skywatch_atomic_test";
  fs::create_directories(dir);
  const std::string path = (dir / "out.csv").string();
  WriteFileAtomically(path, [](std::ostream& o) { o << "good\n"; });
  EXPECT_EQ(ReadWholeFile(path), "good\n");
  EXPECT_THROW(WriteFileAtomically(path,
                                   [](std::ostream& o) {
                                     o << "partial";
                                     throw InputError("boom");
                                   }),
               InputError);
  EXPECT_EQ(ReadWholeFile(path), "good\n");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1) << "temporary file left behind";
  fs::remove_all(dir);
}

TEST(AtomicFile, UnwritableDirectoryIsInputError) {
  EXPECT_THROW(WriteFileAtomically("/nonexistent-dir/x.csv", [](std::ostream& o) { o << 1; }),
               InputError);
  EXPECT_THROW(ReadWholeFile("/nonexistent-dir/x.csv"), InputError);
}

}  // namespace
}  // namespace skywatch
