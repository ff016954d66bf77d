// Inputs the fuzz targets (tests/fuzz/, docs/fuzzing.md) found, fed to the same functions: each failed
// before its fix.
#include <dirent.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "roadmap/catalog.h"
#include "test_support.h"

namespace roadmap {
namespace {

// Open file descriptors of this process.
int openDescriptors() {
  int n = 0;
  DIR* d = opendir("/proc/self/fd");
  while (readdir(d)) ++n;
  closedir(d);
  return n;
}

TEST(FuzzRegression, a_catalog_whose_file_header_is_damaged_is_refused_without_keeping_the_file_open) {
  std::string store = testing::scratchDir("fuzz-catalog-header");
  testing::buildSmall(store, 4);
  {
    std::fstream f(store + "/" + kCatalogFile, std::ios::in | std::ios::out | std::ios::binary);
    f.put('\0');  // "SQLite format 3" loses its first byte
  }
  const int before = openDescriptors();
  for (int i = 0; i < 3; ++i) EXPECT_THROW(Catalog(store, false), std::runtime_error);
  EXPECT_EQ(openDescriptors(), before);
}

}  // namespace
}  // namespace roadmap
