// Tests of the text-field checks of model::Validate (ValidateText in model/validate.cpp): the
// name and the description must be well-formed UTF-8 without control characters, of bounded
// length, and the name must be safe as part of a file name. The rules are in model/spec.h.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "model/builtin_scenarios.h"
#include "model/error.h"
#include "model/model.h"
#include "model/spec_yaml.h"

namespace model {
namespace {

using ::testing::HasSubstr;

/// A valid spec with no source (messages then read "<spec>: field: reason").
ScenarioSpec Train() {
  ScenarioSpec s = LoadScenario("train");
  s.source = {};
  return s;
}

/// The message Validate throws for `spec`; fails the test if it passes.
std::string ValidateError(const ScenarioSpec& spec) {
  try {
    Validate(spec);
  } catch (const SpecError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a SpecError for name '" << spec.name << "', description '"
                << spec.description << "'";
  return "<no error>";
}

std::string NameError(const std::string& name) {
  ScenarioSpec s = Train();
  s.name = name;
  return ValidateError(s);
}

std::string DescriptionError(const std::string& description) {
  ScenarioSpec s = Train();
  s.description = description;
  return ValidateError(s);
}

// ---------------------------------------------------------------------------------------------
// UTF-8.

struct BadUtf8 {
  std::string bytes;   // Appended to "ab" (so the bad sequence starts at byte 2).
  std::string reason;  // After "invalid UTF-8 at byte 2: ".
};

const std::vector<BadUtf8>& BadUtf8Cases() {
  static const std::vector<BadUtf8> cases = {
      {"\x80", "0x80 is a continuation byte without a lead byte"},
      {"\xbf", "0xBF is a continuation byte without a lead byte"},
      {"\xc0\xaf", "0xC0 starts an overlong encoding"},  // '/' in two bytes.
      {"\xc1\xbf", "0xC1 starts an overlong encoding"},
      {"\xe0\x80\xaf", "0xE0 0x80 is an overlong encoding"},
      {"\xe0\x9f\xbf", "0xE0 0x9F is an overlong encoding"},  // U+07FF in three bytes.
      {"\xf0\x80\x80\xaf", "0xF0 0x80 is an overlong encoding"},
      {"\xf0\x8f\xbf\xbf", "0xF0 0x8F is an overlong encoding"},  // U+FFFF in four bytes.
      {"\xed\xa0\x80", "0xED 0xA0 encodes a UTF-16 surrogate (U+D800..U+DFFF)"},
      {"\xed\xbf\xbf", "0xED 0xBF encodes a UTF-16 surrogate (U+D800..U+DFFF)"},
      {"\xf4\x90\x80\x80", "0xF4 0x90 encodes a code point above U+10FFFF"},
      {"\xf5\x80\x80\x80",
       "0xF5 never occurs in UTF-8 (it would start a code point above U+10FFFF)"},
      {"\xf7\xbf\xbf\xbf",
       "0xF7 never occurs in UTF-8 (it would start a code point above U+10FFFF)"},
      {"\xf8\x88\x80\x80\x80", "0xF8 never occurs in UTF-8"},
      {"\xff", "0xFF never occurs in UTF-8"},
      {"\xc3\x28", "0xC3 is followed by 0x28, which is not a continuation byte"},
      {"\xe2\x82\x41", "0xE2 is followed by 0x41, which is not a continuation byte"},
      {"\xe2\x82", "truncated sequence: 0xE2 starts 3 bytes, only 2 left"},
      {"\xf0\x9f\x98", "truncated sequence: 0xF0 starts 4 bytes, only 3 left"},
      {"\xf0\x9f", "truncated sequence: 0xF0 starts 4 bytes, only 2 left"},
      {"\xe2\x41", "0xE2 is followed by 0x41, which is not a continuation byte"},
      {"\xe0\x80", "0xE0 0x80 is an overlong encoding"},
  };
  return cases;
}

TEST(TextFields, DescriptionMustBeWellFormedUtf8) {
  for (const BadUtf8& c : BadUtf8Cases()) {
    SCOPED_TRACE(c.reason);
    EXPECT_EQ(DescriptionError("ab" + c.bytes),
              "<spec>: description: invalid UTF-8 at byte 2: " + c.reason);
  }
}

TEST(TextFields, NameMustBeWellFormedUtf8) {
  // Checked before the file-name characters, so the message says what is wrong with the bytes.
  for (const BadUtf8& c : BadUtf8Cases()) {
    SCOPED_TRACE(c.reason);
    EXPECT_EQ(NameError("ab" + c.bytes), "<spec>: name: invalid UTF-8 at byte 2: " + c.reason);
  }
}

TEST(TextFields, EveryWellFormedBoundaryCodePointIsAccepted) {
  ScenarioSpec s = Train();
  // U+00A0 (first after the C1 controls), U+07FF, U+0800, U+D7FF, U+E000, U+FFFF, U+10000,
  // U+10FFFF, and the usual suspects (e acute, euro sign, an emoji).
  s.description = "\xc2\xa0 \xdf\xbf \xe0\xa0\x80 \xed\x9f\xbf \xee\x80\x80 \xef\xbf\xbf "
                  "\xf0\x90\x80\x80 \xf4\x8f\xbf\xbf \xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80";
  EXPECT_NO_THROW(Validate(s));
}

/// UTF-8 of `cp` in exactly `bytes` bytes (1 to 4), overlong or out of range if asked to: the
/// plain bit layout, independent of the decoder under test.
std::string Encode(char32_t cp, int bytes) {
  if (bytes == 1) return std::string(1, static_cast<char>(cp));
  static constexpr unsigned char kLead[] = {0, 0, 0xC0, 0xE0, 0xF0};
  std::string out(static_cast<std::size_t>(bytes), '\0');
  for (int k = bytes - 1; k > 0; --k, cp >>= 6) out[k] = static_cast<char>(0x80 | (cp & 0x3F));
  out[0] = static_cast<char>(kLead[bytes] | cp);
  return out;
}

int ShortestLength(char32_t cp) { return cp < 0x80 ? 1 : cp < 0x800 ? 2 : cp < 0x10000 ? 3 : 4; }

// Exhaustive over the code space: every Unicode scalar value outside the control ranges is
// accepted in its shortest form; every surrogate, every longer-than-shortest form and every
// 4-byte form above U+10FFFF is rejected.
TEST(TextFields, Utf8AcceptsExactlyTheShortestFormsOfScalarValues) {
  ScenarioSpec s = Train();
  s.description.clear();
  const auto flush = [&] {
    ASSERT_NO_THROW(Validate(s)) << "first bytes " << s.description.substr(0, 8);
    s.description.clear();
  };
  for (char32_t cp = 0xA0; cp <= 0x10FFFF; ++cp) {
    if (cp == 0xD800) cp = 0xE000;
    s.description += Encode(cp, ShortestLength(cp));
    if (s.description.size() > 4090) flush();
  }
  flush();
  const auto rejected = [&](const std::string& bytes) {
    s.description = bytes;
    try {
      Validate(s);
    } catch (const SpecError& e) {
      return std::string(e.what()).find("invalid UTF-8 at byte 0") != std::string::npos;
    }
    return false;
  };
  int wrongly_accepted = 0;
  for (char32_t cp = 0xD800; cp <= 0xDFFF; ++cp) wrongly_accepted += !rejected(Encode(cp, 3));
  // Every overlong form up to U+07FF, then a stride (prime, so every second byte occurs):
  // each rejection throws, and 10^5 throws would make this test slow under ASan.
  for (char32_t cp = 0; cp < 0x10000; cp += cp < 0x800 ? 1 : 13) {
    for (int n = ShortestLength(cp) + 1; n <= 4; ++n) wrongly_accepted += !rejected(Encode(cp, n));
  }
  for (char32_t cp = 0x110000; cp <= 0x1FFFFF; cp += 257) wrongly_accepted += !rejected(Encode(cp, 4));
  EXPECT_EQ(wrongly_accepted, 0);
}

// ---------------------------------------------------------------------------------------------
// Control characters.

TEST(TextFields, NulByteIsRejectedNotAltered) {
  EXPECT_EQ(NameError(std::string("a\0b", 3)),
            "<spec>: name: control character U+0000 (NUL) at byte 1 is not allowed");
  EXPECT_EQ(DescriptionError(std::string("ab\0", 3)),
            "<spec>: description: control character U+0000 (NUL) at byte 2 is not allowed (of "
            "the control characters only newline and tab are)");
  // From a file: the escape loads the NUL exactly, and Compile refuses it with the line.
  try {
    Compile(LoadSpecFromString(
        "robots: {count: 3}\nobjects: {light: 1}\nname: \"ab\\0 cd\"\n", "test.yaml"));
    ADD_FAILURE() << "compiled";
  } catch (const SpecError& e) {
    EXPECT_STREQ(e.what(),
                 "test.yaml:3: name: control character U+0000 (NUL) at byte 2 is not allowed");
  }
}

TEST(TextFields, DescriptionAllowsNewlineAndTabOnly) {
  ScenarioSpec s = Train();
  s.description = "line one\n\tline two\n";
  EXPECT_NO_THROW(Validate(s));
  const std::string tail = " is not allowed (of the control characters only newline and tab are)";
  EXPECT_EQ(DescriptionError("a\rb"),
            "<spec>: description: control character U+000D (carriage return) at byte 1" + tail);
  EXPECT_EQ(DescriptionError("\x1b[31m"),
            "<spec>: description: control character U+001B (escape) at byte 0" + tail);
  EXPECT_EQ(DescriptionError("x\x7f"),
            "<spec>: description: control character U+007F (delete) at byte 1" + tail);
  EXPECT_EQ(DescriptionError("x\x01"),
            "<spec>: description: control character U+0001 at byte 1" + tail);
  EXPECT_EQ(DescriptionError("\xc3\xa9\xc2\x85"),  // e acute, then NEL (a C1 control).
            "<spec>: description: control character U+0085 at byte 2" + tail);
  EXPECT_EQ(DescriptionError("x\xc2\x9f"),
            "<spec>: description: control character U+009F at byte 1" + tail);
}

TEST(TextFields, NameAllowsNoControlCharacters) {
  EXPECT_EQ(NameError("a\nb"),
            "<spec>: name: control character U+000A (newline) at byte 1 is not allowed");
  EXPECT_EQ(NameError("a\tb"),
            "<spec>: name: control character U+0009 (tab) at byte 1 is not allowed");
}

// ---------------------------------------------------------------------------------------------
// Names are parts of file names.

TEST(TextFields, NameHoldsOnlyPortableFileNameCharacters) {
  ScenarioSpec s = Train();
  s.name = "Eval_3L2M1H_4R.v2-b";
  EXPECT_NO_THROW(Validate(s));
  const std::string why =
      " is not allowed: the name is part of output file names, so it may hold only letters "
      "a-z A-Z, digits, '.', '_' and '-'";
  EXPECT_EQ(NameError("a b"), "<spec>: name: character ' ' at byte 1" + why);
  EXPECT_EQ(NameError("out/../x"), "<spec>: name: character '/' at byte 3" + why);
  EXPECT_EQ(NameError("a\\b"), "<spec>: name: character '\\' at byte 1" + why);
  EXPECT_EQ(NameError("a:b"), "<spec>: name: character ':' at byte 1" + why);
  EXPECT_EQ(NameError("caf\xc3\xa9"), "<spec>: name: character U+00E9 at byte 3" + why);
  EXPECT_EQ(NameError("x\xf0\x9f\x98\x80"), "<spec>: name: character U+1F600 at byte 1" + why);
  EXPECT_EQ(NameError(".hidden"),
            "<spec>: name: must not start with '.' (a hidden file, or a file name that reads as "
            "a command-line option)");
  EXPECT_EQ(NameError("-rf"),
            "<spec>: name: must not start with '-' (a hidden file, or a file name that reads as "
            "a command-line option)");
  EXPECT_EQ(NameError(".."), "<spec>: name: must not start with '.' (a hidden file, or a file "
                             "name that reads as a command-line option)");
}

// ---------------------------------------------------------------------------------------------
// Lengths.

TEST(TextFields, LengthsAreBounded) {
  ScenarioSpec s = Train();
  s.name = std::string(64, 'n');
  s.description = std::string(4096, 'd');
  EXPECT_NO_THROW(Validate(s));
  EXPECT_EQ(NameError(std::string(65, 'n')),
            "<spec>: name: is 65 bytes long; at most 64 are allowed");
  EXPECT_EQ(DescriptionError(std::string(4097, 'd')),
            "<spec>: description: is 4097 bytes long; at most 4096 are allowed");
}

// ---------------------------------------------------------------------------------------------
// From a file: the message names the file, the line of the field, the field and the byte.

TEST(TextFields, ErrorsFromAFileNameTheLine) {
  // A raw invalid byte passes yaml-cpp unchanged; before this check `eval` ran every episode
  // and then failed in the JSON writer.
  try {
    Compile(LoadSpecFromString(
        "# a scenario\nname: a\xc3\x28z\nrobots: {count: 3}\nobjects: {light: 1}\n", "s.yaml"));
    ADD_FAILURE() << "compiled";
  } catch (const SpecError& e) {
    EXPECT_STREQ(e.what(), "s.yaml:2: name: invalid UTF-8 at byte 1: 0xC3 is followed by 0x28, "
                           "which is not a continuation byte");
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.field(), "name");
  }
  try {
    Compile(LoadSpecFromString("name: t\nrobots: {count: 3}\nobjects: {light: 1}\ndescription: >-\n"
                               "  first line\n  second \xed\xa0\x80 line\n",
                               "s.yaml"));
    ADD_FAILURE() << "compiled";
  } catch (const SpecError& e) {
    // The byte offset is in the loaded (folded) text: "first line second " is 18 bytes.
    EXPECT_STREQ(e.what(), "s.yaml:4: description: invalid UTF-8 at byte 18: 0xED 0xA0 encodes "
                           "a UTF-16 surrogate (U+D800..U+DFFF)");
  }
}

TEST(TextFields, EveryShippedScenarioPasses) {
  for (const std::string& name : BuiltinScenarioNames()) {
    SCOPED_TRACE(name);
    EXPECT_NO_THROW(Validate(LoadScenario(name)));
  }
}

}  // namespace
}  // namespace model
