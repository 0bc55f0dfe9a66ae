// The shared text and output helpers: escaping, UTF-8 repair, atomic files, all-or-nothing sets.

#include "reports/output.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace reports {
namespace {

using ::testing::HasSubstr;

TEST(MarkdownText, EscapesMarkupMarkdownAndPipes) {
  EXPECT_EQ(MarkdownText("<img src=x onerror=alert(1)>"), "&lt;img src=x onerror=alert(1)&gt;");
  EXPECT_EQ(MarkdownText("a|b"), "a\\|b");
  EXPECT_EQ(MarkdownText("runs/_x_/p.pt"), "runs/\\_x\\_/p.pt");
  EXPECT_EQ(MarkdownText("*[a](b)* `c` ~d~ \\ &"), "\\*\\[a\\](b)\\* \\`c\\` \\~d\\~ \\\\ &amp;");
  EXPECT_EQ(MarkdownText("two\nlines"), "two lines");
  EXPECT_EQ(MarkdownText("plain text 0.5 (ok)"), "plain text 0.5 (ok)");
}

TEST(MarkdownCode, FencesLongerThanTheTextsBackticks) {
  EXPECT_EQ(MarkdownCode("tihdp eval -s a"), "`tihdp eval -s a`");
  EXPECT_EQ(MarkdownCode("a ` b"), "``a ` b``");
  EXPECT_EQ(MarkdownCode("`x``"), "``` `x`` ```");
  EXPECT_EQ(MarkdownCode("<img src=x>"), "`<img src=x>`");  // code spans show tags as text
  EXPECT_EQ(MarkdownCode("a|b"), "`a|b`");
  EXPECT_EQ(MarkdownCode("a|b", /*in_table=*/true), "`a\\|b`");
}

std::filesystem::path Scratch(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("tihdp_output_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Nothing but the listed names in `dir` (no temporary left behind).
std::vector<std::string> Names(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(OutputTest, Utf8ValidationAndRepair) {
  EXPECT_TRUE(IsValidUtf8("plain"));
  EXPECT_TRUE(IsValidUtf8("\xC3\xA9t\xC3\xA9"));
  EXPECT_FALSE(IsValidUtf8("bad\xFF"));
  EXPECT_FALSE(IsValidUtf8("\xC0\xAF"));          // overlong '/'
  EXPECT_FALSE(IsValidUtf8("\xED\xA0\x80"));      // surrogate
  EXPECT_EQ(RepairUtf8("a\xFF" "b"), "a\xEF\xBF\xBD" "b");
}

TEST(OutputTest, EscapesMarkupAndControlCharacters) {
  EXPECT_EQ(XmlEscape("<a & 'b'>\"c\""), "&lt;a &amp; &apos;b&apos;&gt;&quot;c&quot;");
  EXPECT_EQ(XmlEscape("x\ny", true), "x&#10;y");
  EXPECT_EQ(XmlEscape("x\ny", false), "x\ny");
  EXPECT_EQ(XmlEscape(std::string("a\x01" "b\xFF", 4)), "a?b?");
  EXPECT_EQ(HtmlEscape("<script>"), "&lt;script&gt;");
  EXPECT_EQ(Pad("ab", 4), "ab  ");
  EXPECT_EQ(Pad("ab", 4, true), "  ab");
  EXPECT_EQ(Pad("abcdef", 4), "abcdef");
  EXPECT_EQ(Fixed(0.6094, 3), "0.609");
}

TEST(OutputTest, WriteFileAtomicReplacesAndLeavesNoTemporary) {
  const auto dir = Scratch("atomic");
  const std::string path = (dir / "sub" / "r.txt").string();
  WriteFileAtomic(path, "first");
  WriteFileAtomic(path, "second");
  EXPECT_EQ(Slurp(path), "second");
  EXPECT_EQ(Names(dir / "sub"), std::vector<std::string>{"r.txt"});
  // A target that is a directory fails with its name, and the directory is untouched.
  std::filesystem::create_directories(dir / "isdir");
  EXPECT_THAT([&] { WriteFileAtomic((dir / "isdir").string(), "x"); },
              testing::ThrowsMessage<std::runtime_error>(HasSubstr("is a directory")));
  std::filesystem::remove_all(dir);
}

TEST(OutputTest, OutputSetIsAllOrNothing) {
  const auto dir = Scratch("set");
  WriteFileAtomic((dir / "a.txt").string(), "old a");
  // The second file cannot be created (its parent is a regular file): the first file keeps its
  // old content and no temporary is left, although the first temporary was already written.
  std::ofstream((dir / "blocker").string()) << "a file, not a directory";
  OutputSet set;
  set.Add((dir / "a.txt").string(), "new a");
  set.Add((dir / "blocker" / "b.txt").string(), "new b");
  EXPECT_THROW(set.Commit(), std::runtime_error);
  EXPECT_EQ(Slurp(dir / "a.txt"), "old a");
  EXPECT_EQ(Names(dir), (std::vector<std::string>{"a.txt", "blocker"}));

  OutputSet good;
  good.Add((dir / "a.txt").string(), "new a");
  good.Add((dir / "c.txt").string(), "new c");
  EXPECT_THROW(good.Add((dir / "c.txt").string(), "twice"), std::invalid_argument);
  const auto written = good.Commit();
  EXPECT_EQ(written.size(), 2u);
  EXPECT_EQ(Slurp(dir / "a.txt"), "new a");
  EXPECT_EQ(Slurp(dir / "c.txt"), "new c");
  std::filesystem::remove_all(dir);
}

TEST(OutputTest, CheckWritableNamesThePathAndReason) {
  const auto dir = Scratch("writable");
  EXPECT_EQ(CheckWritable((dir / "new" / "x.json").string()), "");
  EXPECT_EQ(CheckWritableDirectory((dir / "out").string()), "");
  EXPECT_THAT(CheckWritable("/proc/1/xx/results.json"), HasSubstr("/proc/1/xx"));
  EXPECT_THAT(CheckWritableDirectory("/proc/1/xx"), HasSubstr("/proc/1/xx"));
  EXPECT_EQ(Names(dir), (std::vector<std::string>{"new", "out"}));  // the probes are gone
  std::filesystem::remove_all(dir);
}

// A temporary left by an earlier process with our pid (killed before it cleaned up; pids repeat
// in containers) blocks neither the check nor the write. Before: "cannot create a file there:
// File exists" (the probe used the temporary's name with O_EXCL). A symlink planted under the
// temporary's name is not followed.
TEST(OutputTest, LeftoverTemporaryBlocksNothingAndSymlinksAreNotFollowed) {
  const auto dir = Scratch("leftover");
  const std::string path = (dir / "r.json").string();
  { std::ofstream(TemporaryPathFor(path)) << "stale"; }
  EXPECT_EQ(CheckWritable(path), "");
  WriteFileAtomic(path, "fresh");
  EXPECT_EQ(Slurp(path), "fresh");
  const auto victim = dir / "victim.txt";
  { std::ofstream(victim) << "keep"; }
  std::filesystem::create_symlink(victim, TemporaryPathFor(path));
  WriteFileAtomic(path, "again");
  EXPECT_EQ(Slurp(path), "again");
  EXPECT_EQ(Slurp(victim), "keep");
  EXPECT_EQ(Names(dir), (std::vector<std::string>{"r.json", "victim.txt"}));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace reports
