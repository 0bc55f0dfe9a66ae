#pragma once
// The one set of text and file-output helpers of every formatter and command: escaping for
// XML/HTML, UTF-8 repair, fixed-width padding, and writing output files so that a reader never
// sees a half-written file and a run never leaves a partial set of files.
//
// Writing a file: the text is written to a temporary file in the same directory, fsynced,
// and renamed over the final name (rename is atomic within a file system). A run with several
// output files (report.md, report.html, results.json) formats all of them in memory first, then
// commits them with OutputSet: every temporary is written and synced before the first rename,
// so a failure while writing (a full disk, a name that cannot be created) leaves the previous
// files untouched and no temporary behind. The renames that follow are not one transaction:
// one that fails (only if the directory itself changes under the run, e.g. is removed) leaves
// the files renamed before it in place, and the error names the file.

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace reports {

// --- Text. ---

/// Length of the valid UTF-8 sequence that starts at s[i], or 0 if none does (overlong forms,
/// surrogates and code points above U+10FFFF are invalid). U+FFFE and U+FFFF count as invalid
/// too: they are not XML characters.
std::size_t Utf8SequenceLength(std::string_view s, std::size_t i);
/// True if `s` is entirely valid UTF-8 (in the sense of Utf8SequenceLength).
bool IsValidUtf8(std::string_view s);
/// `s` with every invalid byte replaced by U+FFFD.
std::string RepairUtf8(std::string_view s);

/// Escapes text for XML 1.0 content or (attribute = true) attribute values: markup characters
/// as entities, line breaks in attributes as character references, other control characters
/// and invalid UTF-8 as '?'. The result is always well-formed.
std::string XmlEscape(std::string_view s, bool attribute = false);
/// XmlEscape for HTML text and double-quoted attribute values.
std::string HtmlEscape(std::string_view s);

/// Text for Markdown (report.md): a name or message a user gave, shown as itself wherever it
/// stands, a table cell included. HTML's markup characters become entities (&lt; &gt; &amp;:
/// no raw tag reaches a renderer), the characters that start Markdown's inline constructs and
/// table cells are backslash-escaped (\ ` * _ [ ] ~ |), and line breaks become spaces.
std::string MarkdownText(std::string_view s);
/// `s` as a Markdown code span (for commands and file names): fenced with one more backtick
/// than its longest run of backticks (padded with spaces where it starts or ends with one),
/// line breaks as spaces, and `|` as `\|` when `in_table` (GFM tables split cells on a bare
/// pipe even inside code spans, and show "\|" there as "|").
std::string MarkdownCode(std::string_view s, bool in_table = false);

/// `s` padded with spaces on the right (left = false) or left to at least `width` bytes.
std::string Pad(std::string_view s, std::size_t width, bool left = false);
/// printf("%.*f") as a string.
std::string Fixed(double x, int decimals);

// --- Files. ---

/// Writes `text` to `path` atomically (temporary in the same directory, fsync, rename, fsync of
/// the directory). Creates the parent directory if needed.
/// @throws std::runtime_error naming the path and the reason; the temporary is removed and a
///   previous file at `path` is left as it was.
void WriteFileAtomic(const std::string& path, std::string_view text);

/// Checks that a file can be created at `path` before any work is done: creates its parent
/// directory if needed, then creates and removes a probe file there.
/// @return empty if writable, else "<path>: <reason>".
std::string CheckWritable(const std::string& path);
/// CheckWritable for a directory that will receive files (created if needed).
std::string CheckWritableDirectory(const std::string& dir);

/// The temporary name WriteFileAtomic and OutputSet use for `path`:
/// "<dir>/.<name>.tmp.<pid>", hidden and unique per process.
std::string TemporaryPathFor(const std::string& path);

/// A set of output files committed all-or-nothing (see the top of this file).
class OutputSet {
 public:
  /// Adds a file; `text` is copied. @throws std::invalid_argument if `path` was already added.
  void Add(std::string path, std::string text);
  /// Writes and syncs every temporary, then renames them all into place.
  /// @throws std::runtime_error naming the file and reason if any temporary cannot be written:
  ///   then no final file has been touched and no temporary is left; or if a rename fails
  ///   (see the top of this file), after removing the temporaries not yet renamed.
  /// @return the final paths, in the order added.
  std::vector<std::string> Commit();

 private:
  std::vector<std::pair<std::string, std::string>> files_;
};

/// A file too large to format in memory (a rollout), streamed to a temporary in its directory
/// and renamed to its final name by Commit(). Destroyed without Commit() (an error, an
/// interrupt unwinding the stack) it removes the temporary, so no partial file is ever left,
/// under either name.
class StreamedFile {
 public:
  /// Creates the temporary (and the parent directory).
  /// @throws std::runtime_error naming the path and reason.
  explicit StreamedFile(std::string path);
  ~StreamedFile();
  StreamedFile(const StreamedFile&) = delete;
  StreamedFile& operator=(const StreamedFile&) = delete;

  std::ostream& stream();
  const std::string& path() const { return path_; }
  const std::string& temporary_path() const { return temp_; }
  /// Flushes, syncs and renames into place. @throws std::runtime_error on failure (the
  /// temporary is removed).
  void Commit();

 private:
  std::string path_, temp_;
  std::unique_ptr<std::ofstream> out_;
  bool committed_ = false;
};

}  // namespace reports
