/**
 * @file test_data.h
 * @brief Where tests find the real recorded data (../shared/data from the project root, or
 * the directory in the environment variable DFS_DATA_DIR). Tests that need it call
 * DFS_REQUIRE_DATA(subdir) and are skipped, with a message, when it is absent.
 */
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <sys/stat.h>

namespace dfs_test {

inline std::string dataDir() {
  const char* env = std::getenv("DFS_DATA_DIR");
  if (env != nullptr && *env != '\0') return env;
  return DFS_DEFAULT_DATA_DIR;
}

inline std::string dataPath(const std::string& rel) { return dataDir() + "/" + rel; }

inline bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

}  // namespace dfs_test

/// Skip the current test (GTEST_SKIP, reported as skipped) when a data folder is missing.
#define DFS_REQUIRE_DATA(rel)                                                      \
  do {                                                                             \
    if (!dfs_test::exists(dfs_test::dataPath(rel))) {                              \
      GTEST_SKIP() << "real data not found at " << dfs_test::dataPath(rel)         \
                   << " (set DFS_DATA_DIR); skipping";                            \
    }                                                                              \
  } while (0)
