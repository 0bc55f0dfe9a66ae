#include "reports/output.h"

#include <algorithm>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace reports {

std::size_t Utf8SequenceLength(std::string_view s, std::size_t i) {
  const auto b = static_cast<unsigned char>(s[i]);
  const std::size_t n = b < 0x80           ? 1
                        : (b >> 5) == 0x6  ? 2
                        : (b >> 4) == 0xE  ? 3
                        : (b >> 3) == 0x1E ? 4
                                           : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return 0;
  }
  const auto b1 = n > 1 ? static_cast<unsigned char>(s[i + 1]) : 0;
  if (n == 2 && b < 0xC2) return 0;                 // overlong
  if (n == 3 && b == 0xE0 && b1 < 0xA0) return 0;   // overlong
  if (n == 3 && b == 0xED && b1 >= 0xA0) return 0;  // UTF-16 surrogate
  if (n == 3 && b == 0xEF && b1 == 0xBF &&          // U+FFFE, U+FFFF: not XML characters
      static_cast<unsigned char>(s[i + 2]) >= 0xBE)
    return 0;
  if (n == 4 && ((b == 0xF0 && b1 < 0x90) || b > 0xF4 || (b == 0xF4 && b1 >= 0x90))) return 0;
  return n;
}

bool IsValidUtf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = Utf8SequenceLength(s, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

std::string RepairUtf8(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = Utf8SequenceLength(s, i);
    if (n == 0) {
      out += "\xEF\xBF\xBD";
      ++i;
    } else {
      out.append(s, i, n);
      i += n;
    }
  }
  return out;
}

std::string XmlEscape(std::string_view s, bool attribute) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const char c = s[i];
    const std::size_t n = Utf8SequenceLength(s, i);
    if (n == 0) {
      out += '?';
      ++i;
      continue;
    }
    if (n > 1) {
      out.append(s, i, n);
      i += n;
      continue;
    }
    ++i;
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      case '\n': out += attribute ? "&#10;" : "\n"; break;
      case '\t': out += attribute ? "&#9;" : "\t"; break;
      case '\r': out += "&#13;"; break;
      default: out += static_cast<unsigned char>(c) < 0x20 ? '?' : c;
    }
  }
  return out;
}

std::string HtmlEscape(std::string_view s) { return XmlEscape(s, /*attribute=*/true); }

std::string MarkdownText(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '\\': case '`': case '*': case '_': case '[': case ']': case '~': case '|':
        out += '\\';
        out += c;
        break;
      case '\n': case '\r': out += ' '; break;
      default: out += c;
    }
  }
  return out;
}

std::string MarkdownCode(std::string_view s, bool in_table) {
  std::string body;
  std::size_t run = 0, longest = 0;
  for (const char c : s) {
    run = c == '`' ? run + 1 : 0;
    longest = std::max(longest, run);
    if (c == '\n' || c == '\r') {
      body += ' ';
    } else if (c == '|' && in_table) {
      body += "\\|";
    } else {
      body += c;
    }
  }
  const std::string fence(longest + 1, '`');
  const bool pad = !body.empty() && (body.front() == '`' || body.back() == '`');
  return fence + (pad ? " " : "") + body + (pad ? " " : "") + fence;
}

std::string Pad(std::string_view s, std::size_t width, bool left) {
  std::string out(s);
  if (out.size() >= width) return out;
  const std::string fill(width - out.size(), ' ');
  return left ? fill + out : out + fill;
}

std::string Fixed(double x, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

namespace {

std::string Errno(int err) { return std::strerror(err); }

// Writes all of `text` to a new file and fsyncs it; throws naming `path` on any failure.
void WriteAndSync(const std::string& path, std::string_view text) {
  // The temporary's name is ours (it carries our pid): one left by an earlier process with the
  // same pid (killed before it could clean up) is removed, and the file is created anew, never
  // through a symlink planted under that name.
  ::unlink(path.c_str());
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path + ": cannot create: " + Errno(errno));
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      throw std::runtime_error(path + ": write failed: " + Errno(err));
    }
    done += static_cast<std::size_t>(n);
  }
  // Without the fsync a power loss after the rename could leave the final name pointing at an
  // empty file on some file systems (ext4 with delalloc, XFS).
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    throw std::runtime_error(path + ": fsync failed: " + Errno(err));
  }
  if (::close(fd) != 0) throw std::runtime_error(path + ": close failed: " + Errno(errno));
}

// Best effort: makes the renames durable; some file systems refuse to open directories.
void SyncDirectory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

void CreateParent(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec) {
    throw std::runtime_error(parent.string() + ": cannot create directory: " + ec.message());
  }
}

}  // namespace

std::string TemporaryPathFor(const std::string& path) {
  const std::filesystem::path p(path);
  const std::filesystem::path name =
      "." + p.filename().string() + ".tmp." + std::to_string(::getpid());
  return (p.parent_path() / name).string();
}

void WriteFileAtomic(const std::string& path, std::string_view text) {
  OutputSet set;
  set.Add(path, std::string(text));
  set.Commit();
}

std::string CheckWritable(const std::string& path) {
  try {
    CreateParent(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return path + ": is a directory";
  // A probe of its own, unique (mkstemp), so that no leftover file can make it fail.
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::string probe = ((parent.empty() ? std::filesystem::path(".") : parent) /
                       ".tihdp-probe.XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) return path + ": cannot create a file there: " + Errno(errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return {};
}

std::string CheckWritableDirectory(const std::string& dir) {
  return CheckWritable((std::filesystem::path(dir) / "probe").string());
}

void OutputSet::Add(std::string path, std::string text) {
  for (const auto& f : files_) {
    if (f.first == path) throw std::invalid_argument("OutputSet: " + path + " added twice");
  }
  files_.emplace_back(std::move(path), std::move(text));
}

std::vector<std::string> OutputSet::Commit() {
  std::vector<std::string> temps;
  auto remove_temps = [&temps]() {
    for (const std::string& t : temps) ::unlink(t.c_str());
  };
  // Phase 1: every temporary written and synced; nothing under a final name changes.
  try {
    for (const auto& [path, text] : files_) {
      CreateParent(path);
      std::error_code ec;
      if (std::filesystem::is_directory(path, ec)) {
        throw std::runtime_error(path + ": is a directory");
      }
      temps.push_back(TemporaryPathFor(path));
      WriteAndSync(temps.back(), text);
    }
  } catch (...) {
    remove_temps();
    throw;
  }
  // Phase 2: renames only. After phase 1 they fail only if the directory itself changes under
  // us; the temporaries not yet renamed are removed then.
  std::vector<std::string> written;
  for (std::size_t k = 0; k < files_.size(); ++k) {
    if (std::rename(temps[k].c_str(), files_[k].first.c_str()) != 0) {
      const int err = errno;
      for (std::size_t j = k; j < temps.size(); ++j) ::unlink(temps[j].c_str());
      throw std::runtime_error(files_[k].first + ": cannot rename from " + temps[k] + ": " +
                               Errno(err));
    }
    written.push_back(files_[k].first);
  }
  for (const auto& f : files_) SyncDirectory(std::filesystem::path(f.first).parent_path());
  return written;
}

StreamedFile::StreamedFile(std::string path) : path_(std::move(path)) {
  CreateParent(path_);
  std::error_code ec;
  if (std::filesystem::is_directory(path_, ec)) throw std::runtime_error(path_ + ": is a directory");
  temp_ = TemporaryPathFor(path_);
  out_ = std::make_unique<std::ofstream>(temp_, std::ios::binary | std::ios::trunc);
  if (!*out_) throw std::runtime_error(temp_ + ": cannot create: " + Errno(errno));
}

StreamedFile::~StreamedFile() {
  if (committed_) return;
  out_.reset();
  ::unlink(temp_.c_str());
}

std::ostream& StreamedFile::stream() { return *out_; }

void StreamedFile::Commit() {
  out_->flush();
  out_->close();
  if (!*out_) throw std::runtime_error(temp_ + ": write failed");
  // fsync through a fresh descriptor: std::ofstream does not expose its own.
  const int fd = ::open(temp_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const int err = errno;
    if (fd >= 0) ::close(fd);
    throw std::runtime_error(temp_ + ": fsync failed: " + Errno(err));
  }
  ::close(fd);
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    throw std::runtime_error(path_ + ": cannot rename from " + temp_ + ": " + Errno(errno));
  }
  committed_ = true;
  SyncDirectory(std::filesystem::path(path_).parent_path());
}

}  // namespace reports
