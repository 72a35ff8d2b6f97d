// `bevelsim check` and `bevelsim keys` as a user runs them: bundled examples accepted, every
// malformed fixture refused with one line naming file, line, key and problem, exit status 2.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <regex>

#include "cli.hpp"

namespace fs = std::filesystem;
using bevelsim::test::run;

namespace {
const fs::path kSource = BEVELSIM_SOURCE_DIR;
const std::string kCli = BEVELSIM_CLI;

std::string header_value(const std::string& text, const std::string& tag) {
  const auto p = text.find("# " + tag + ": ");
  if (p == std::string::npos) return {};
  const auto b = p + tag.size() + 4;
  return text.substr(b, text.find('\n', b) - b);
}
unsigned marked_line(const std::string& text) {
  unsigned line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text.compare(i, 15, "# <- error here") == 0) return line;
    if (text[i] == '\n') ++line;
  }
  return 1;
}
fs::path scratch() {
  return bevelsim::test::scratch_dir("bevelsim-fixtures");
}
void expect_one_line_error(const bevelsim::test::CliResult& r, const std::string& file) {
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  EXPECT_EQ(r.err.rfind(file, 0), 0u) << "starts with the file name: " << r.err;
}
}  // namespace

TEST(CliCheck, BundledExamplesAreValid) {
  int n = 0;
  for (const char* dir : {"data/examples", "data/scenarios"})
    for (const auto& entry : fs::directory_iterator(kSource / dir)) {
      if (entry.path().extension() != ".toml") continue;
      SCOPED_TRACE(entry.path().string());
      ++n;
      const auto r = run(kCli + " check " + entry.path().string());
      EXPECT_EQ(r.status, 0) << r.err;
      EXPECT_NE(r.out.find("valid"), std::string::npos);
      EXPECT_TRUE(r.err.empty()) << r.err;
    }
  EXPECT_GE(n, 3);
}

TEST(CliCheck, MalformedFixtures) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(kSource / "tests/fixtures/bad")) {
    const fs::path f = entry.path();
    SCOPED_TRACE(f.filename().string());
    const std::string text = bevelsim::test::slurp(f);
    const auto r = run(kCli + " check " + f.string());
    expect_one_line_error(r, f.string());
    const std::string where = f.string() + ":" + std::to_string(marked_line(text)) + ":";
    EXPECT_EQ(r.err.rfind(where, 0), 0u) << "expected " << where << " in: " << r.err;
    const std::string key = header_value(text, "expect-key");
    if (!key.empty()) {
      EXPECT_NE(r.err.find("error: " + key), std::string::npos) << r.err;
    }
    const std::string problem = header_value(text, "expect-problem");
    if (!problem.empty()) {
      EXPECT_NE(r.err.find(problem), std::string::npos) << r.err;
    }
    ++n;
  }
  EXPECT_GE(n, 10);
}

TEST(CliCheck, HostileFilesDoNotCrash) {
  const fs::path d = scratch();
  std::vector<std::pair<fs::path, std::string>> files;
  {
    const fs::path p = d / "nesting_10mb.toml";
    std::ofstream o(p);
    o << "format_version = \"1.0\"\nkind = \"gear-set\"\n[";
    for (std::size_t i = 0; i < (5u << 20); ++i) o << "a.";
    o << "a]\n";
    files.emplace_back(p, "nesting deeper");
  }
  {
    const fs::path p = d / "arrays_10mb.toml";
    std::ofstream o(p);
    o << "a = " << std::string(10u << 20, '[');
    files.emplace_back(p, "nesting deeper");
  }
  {
    const fs::path p = d / "garbage.toml";
    std::mt19937 rng(7);
    std::string g(1 << 16, ' ');
    for (char& c : g) c = static_cast<char>(rng() & 0xFF);
    std::ofstream(p, std::ios::binary) << g;
    files.emplace_back(p, "error:");
  }
  for (const auto& [p, fragment] : files) {
    SCOPED_TRACE(p.string());
    const auto r = run(kCli + " check " + p.string(), 120);
    expect_one_line_error(r, p.string());
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
    fs::remove(p);
  }
}

TEST(CliCheck, MissingFileAndUsage) {
  auto r = run(kCli + " check /nonexistent/gears.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/nonexistent/gears.toml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
  r = run(kCli + " check");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("usage"), std::string::npos);
  r = run(kCli + " frobnicate");
  EXPECT_EQ(r.status, 2);
  r = run(kCli + " check " + (kSource / "data").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("directory"), std::string::npos) << r.err;
}

TEST(CliKeys, ReferenceDocIsCurrent) {
  const auto r = run(kCli + " keys");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string doc = bevelsim::test::slurp(kSource / "docs/input-reference.md");
  EXPECT_EQ(r.out, doc) << "docs/input-reference.md is stale: regenerate it with `bevelsim keys > docs/input-reference.md`";
}
