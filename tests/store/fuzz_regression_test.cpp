// Inputs the fuzz targets (tests/fuzz/, docs/fuzzing.md) found, fed to the same functions: each failed
// before its fix.
#include <dirent.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <fstream>
#include <string>

#include "roadmap/model/discretization.h"
#include "roadmap/store/catalog.h"
#include "roadmap/store/reader.h"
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

void execSql(const std::string& store, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((store + "/" + kCatalogFile).c_str(), &db), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
}

TEST(FuzzRegression, a_catalog_row_with_an_impossible_discretization_is_a_damaged_store) {
  std::string store = testing::scratchDir("fuzz-catalog-samples");
  testing::buildSmall(store, 4);
  execSql(store, "UPDATE roadmaps SET samples_per_actuator = '$'");
  std::string message;
  try {
    Roadmap::openNewest(store);
  } catch (const std::runtime_error& e) {
    message = e.what();
  } catch (const std::exception& e) {
    FAIL() << "not a runtime_error: " << e.what();
  }
  EXPECT_NE(message.find("samples per actuator"), std::string::npos) << message;
}

TEST(FuzzRegression, a_discretization_too_fine_is_refused_before_its_sample_grid_is_sized) {
  Discretization disc;
  setSamples(disc, 46341);  // its square exceeds an int
  EXPECT_THROW(SampleSet(RobotDescription{}, disc), std::invalid_argument);
}

}  // namespace
}  // namespace roadmap
