// One way to find the decks' data (spec/reference_dir.h): METACHRON_REFERENCE_DIR, then the
// fetch script's cache, then the place beside the checkout; a directory without the decks'
// layout does not count, and the message says where it looked.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <unistd.h>

#include "spec/reference_dir.h"

namespace metachron::spec {
namespace {

namespace fs = std::filesystem;

class ReferenceDirSearch : public ::testing::Test {
 protected:
  fs::path root = fs::temp_directory_path() / ("metachron-refdir-" + std::to_string(::getpid()));
  std::string saved_env, saved_xdg;
  bool had_env = false, had_xdg = false;
  void SetUp() override {
    if (const char* v = std::getenv("METACHRON_REFERENCE_DIR")) had_env = true, saved_env = v;
    if (const char* v = std::getenv("XDG_CACHE_HOME")) had_xdg = true, saved_xdg = v;
    ::unsetenv("METACHRON_REFERENCE_DIR");
    ::setenv("XDG_CACHE_HOME", (root / "cache").c_str(), 1);
  }
  void TearDown() override {
    had_env ? ::setenv("METACHRON_REFERENCE_DIR", saved_env.c_str(), 1) : ::unsetenv("METACHRON_REFERENCE_DIR");
    had_xdg ? ::setenv("XDG_CACHE_HOME", saved_xdg.c_str(), 1) : ::unsetenv("XDG_CACHE_HOME");
    fs::remove_all(root);
  }
  std::string decks(const std::string& name) {
    fs::create_directories(root / name / "crawling");
    return fs::weakly_canonical(root / name).string();
  }
};

TEST_F(ReferenceDirSearch, TheEnvironmentThenTheCacheThenBesideTheCheckout) {
  const std::string beside = decks("shared/reference");
  ReferenceLocation r = find_reference_dir(beside);
  EXPECT_EQ(r.dir, beside);
  EXPECT_EQ(r.source, "beside the checkout");
  EXPECT_NE(describe(r).find("no decks in"), std::string::npos) << "the empty cache is named: " << describe(r);

  const std::string cache = decks("cache/metachron/reference");
  r = find_reference_dir(beside);
  EXPECT_EQ(r.dir, cache);
  EXPECT_EQ(r.source, "the fetch script's cache");

  const std::string mine = decks("mine");
  ::setenv("METACHRON_REFERENCE_DIR", mine.c_str(), 1);
  r = find_reference_dir(beside);
  EXPECT_EQ(r.dir, mine);
  EXPECT_EQ(r.source, "METACHRON_REFERENCE_DIR");
  EXPECT_EQ(describe(r), mine + " (from METACHRON_REFERENCE_DIR)");
}

TEST_F(ReferenceDirSearch, AFolderWithoutTheDecksIsNotThemAndTheMessageSaysWhereItLooked) {
  fs::create_directories(root / "empty");
  ::setenv("METACHRON_REFERENCE_DIR", (root / "empty").c_str(), 1);
  const ReferenceLocation r = find_reference_dir((root / "absent").string());
  EXPECT_EQ(r.dir, "");
  ASSERT_EQ(r.searched.size(), 3u);
  const std::string text = describe(r);
  EXPECT_NE(text.find((root / "empty").string() + " (METACHRON_REFERENCE_DIR)"), std::string::npos) << text;
  EXPECT_NE(text.find("scripts/fetch-reference.sh"), std::string::npos) << text;
}

}  // namespace
}  // namespace metachron::spec
