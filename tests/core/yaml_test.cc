// The strict YAML reader: the tree and its 1-based marks, nulls and quoting, and each refusal by
// its exact message (malformed text, duplicate and non-scalar keys, anchors, aliases, tags,
// several documents, nesting and size limits).
#include "core/yaml.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "tests/common/error_of.h"

namespace skytrack::yaml {
namespace {

std::string ErrorOf(const std::string& text, const ParseLimits& limits = {}) {
  return skytrack::testing::ErrorOf([&] { Parse(text, "f.yaml", limits); });
}

TEST(Yaml, BuildsTheTreeWithOneBasedMarks) {
  const auto root = Parse("a: 1\nb:\n  - x\n  - {c: \"q\"}\n", "f.yaml");
  ASSERT_TRUE(root.has_value());
  ASSERT_TRUE(root->IsMapping());
  EXPECT_EQ(root->mark.line, 1);
  EXPECT_EQ(root->mark.column, 1);
  ASSERT_EQ(root->entries.size(), 2u);
  EXPECT_EQ(root->entries[0].key.scalar, "a");
  EXPECT_EQ(root->entries[0].value.scalar, "1");
  EXPECT_EQ(root->entries[0].value.mark.column, 4);
  const Node* b = root->Find("b");
  ASSERT_NE(b, nullptr);
  ASSERT_TRUE(b->IsSequence());
  ASSERT_EQ(b->items.size(), 2u);
  EXPECT_EQ(b->items[1].mark.line, 4);
  EXPECT_EQ(b->items[1].mark.column, 5);
  const Node* c = b->items[1].Find("c");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->quoted);
  EXPECT_FALSE(c->IsPlainScalar());
  EXPECT_EQ(Shown(*c), "\"q\"");
  EXPECT_EQ(root->Find("nope"), nullptr);
}

TEST(Yaml, PlainNullSpellingsAreNullQuotedOnesAreText) {
  const auto root = Parse("a:\nb: ~\nc: null\nd: NULL\ne: \"\"\nf: 'null'\ng: nil\n", "f.yaml");
  ASSERT_TRUE(root.has_value());
  for (const char* k : {"a", "b", "c", "d"}) EXPECT_TRUE(root->Find(k)->IsNull()) << k;
  for (const char* k : {"e", "f", "g"}) EXPECT_TRUE(root->Find(k)->IsScalar()) << k;
  EXPECT_EQ(Shown(*root->Find("b")), "null");
  EXPECT_EQ(Shown(*root->Find("f")), "\"null\"");
}

TEST(Yaml, ShownCutsLongAndMultiLineText) {
  const auto root = Parse("a: |\n  one\n  two\nb: " + std::string(70, 'x') + "\n", "f.yaml");
  EXPECT_EQ(Shown(*root->Find("a")), "\"one...\"");
  EXPECT_EQ(Shown(*root->Find("b")), std::string(60, 'x') + "...");
  EXPECT_EQ(Shown(Node{}), "null");
}

TEST(Yaml, NoDocumentIsNullopt) {
  EXPECT_FALSE(Parse("", "f.yaml").has_value());
  EXPECT_FALSE(Parse("# only a comment\n\n", "f.yaml").has_value());
}

TEST(Yaml, MalformedTextNamesThePlace) {
  EXPECT_EQ(ErrorOf("a: b: c\n"), "f.yaml:1:5: error: invalid YAML: illegal map value");
  EXPECT_EQ(ErrorOf("a: [1, 2\n"), "f.yaml:2:1: error: invalid YAML: end of sequence flow not found");
  EXPECT_EQ(ErrorOf(",\n"),
            "f.yaml:1:1: error: invalid YAML: did not find expected node content while parsing "
            "a block node");
  // Reader errors (bad bytes) give an offset only: the place is worked out from it.
  EXPECT_EQ(ErrorOf("a: 1\nb: \xff\n"),
            "f.yaml:2:4: error: invalid YAML: invalid leading UTF-8 octet (byte 0xff)");
  EXPECT_EQ(ErrorOf(std::string("a: x\0y\n", 7)),
            "f.yaml:1:5: error: invalid YAML: control characters are not allowed (byte 0x00)");
}

TEST(Yaml, KeysAreScalarsGivenOnce) {
  EXPECT_EQ(ErrorOf("a: 1\nm:\n  k: 1\n  k: [2]\n"),
            "f.yaml:4:3: error: m.k: [...]: duplicate key (first given on line 3)");
  EXPECT_EQ(ErrorOf("l:\n  - {x: 1, x: 2}\n"),
            "f.yaml:2:12: error: l[0].x: 2: duplicate key (first given on line 2)");
  EXPECT_EQ(ErrorOf("m:\n  ? [a]\n  : 1\n"), "f.yaml:2:5: error: m: [...]: keys must be plain names");
  EXPECT_EQ(ErrorOf("~: 1\n"), "f.yaml:1:1: error: null: keys must be plain names");
  // The same text quoted and plain is the same key.
  EXPECT_EQ(ErrorOf("a: 1\n\"a\": 2\n"), "f.yaml:2:1: error: a: 2: duplicate key (first given on line 1)");
}

TEST(Yaml, AnchorsAliasesAndTagsAreRefused) {
  EXPECT_EQ(ErrorOf("a: &x 1\n"), "f.yaml:1:4: error: &x: anchors (&name) are not supported");
  EXPECT_EQ(ErrorOf("a: *x\n"),
            "f.yaml:1:4: error: *x: aliases (*name) are not supported; write the value out");
  EXPECT_EQ(ErrorOf("a: !!str 1\n"),
            "f.yaml:1:4: error: tag:yaml.org,2002:str: tags (!name, !!type) are not supported");
}

TEST(Yaml, ExactlyOneDocument) {
  EXPECT_EQ(ErrorOf("a: 1\n---\nb: 2\n"),
            "f.yaml:3:1: error: a YAML file holds exactly one YAML document");
  ParseLimits limits;
  limits.file_kind = "tracker file";
  EXPECT_EQ(ErrorOf("a: 1\n--- [2]\n", limits),
            "f.yaml:2:5: error: a tracker file holds exactly one YAML document");
  EXPECT_EQ(ErrorOf("--- a\n...\n"), "");
}

TEST(Yaml, NestingIsBounded) {
  ParseLimits limits;
  limits.max_depth = 3;
  EXPECT_EQ(ErrorOf("a: [[1]]\n", limits), "");
  EXPECT_EQ(ErrorOf("a: [[[1]]]\n", limits),
            "f.yaml:1:6: error: a[0][0]: lists and maps nested deeper than 3 levels");
  // The default bound, on a deep input that a recursive reader would not survive.
  const std::string deep(200000, '[');
  EXPECT_EQ(ErrorOf(deep), "f.yaml:1:65: error: " + std::string() + "[0]" +
                               [] {
                                 std::string p;
                                 for (int i = 0; i < 63; ++i) p += "[0]";
                                 return p;
                               }() +
                               ": lists and maps nested deeper than 64 levels");
}

TEST(Yaml, SizeIsBounded) {
  ParseLimits limits;
  limits.max_bytes = 10;
  EXPECT_EQ(ErrorOf("a: 123456\n", limits), "");
  EXPECT_EQ(ErrorOf("a: 1234567\n", limits),
            "f.yaml: error: more than 10 bytes: too large for a YAML input file");
  EXPECT_EQ(ParseLimits{}.max_bytes, size_t{1} << 20);
}

// Inputs of the largest accepted size parse in well under a second (processor time: the machine
// running the tests may be busy).
// A guard against hangs and quadratic behaviour on the largest input (a linear parse takes well
// under a second in Release, a few seconds under ASan; a quadratic one would take minutes), not a
// speed figure: speed belongs in benchmarks.
TEST(Yaml, OneMebibyteParsesInBoundedTime) {
  std::string wide = "a: [";
  while (wide.size() < (size_t{1} << 20) - 8) wide += "1, ";
  wide += "1]\n";
  std::string keys;
  for (int i = 0; keys.size() < (size_t{1} << 20) - 32; ++i) keys += "k" + std::to_string(i) + ": 1\n";
  std::string dup = keys + "k0: 2\n";
  for (const std::string* text : {&wide, &keys, &dup}) {
    const std::clock_t t0 = std::clock();
    ErrorOf(*text);
    const double s = static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
    std::printf("%.3f s for %s...\n", s, text->substr(0, 12).c_str());
    EXPECT_LT(s, 20.0) << text->substr(0, 20);
  }
  EXPECT_NE(ErrorOf(dup).find("duplicate key (first given on line 1)"), std::string::npos);
}

TEST(Yaml, ReadFileBoundedStopsPastTheLimit) {
  const std::string path = ::testing::TempDir() + "/skytrack_yaml_bounded.txt";
  std::ofstream(path) << std::string(100, 'x');
  std::string text;
  ASSERT_TRUE(ReadFileBounded(path, 10, &text));
  EXPECT_EQ(text.size(), 11u);
  ASSERT_TRUE(ReadFileBounded(path, 1000, &text));
  EXPECT_EQ(text.size(), 100u);
  EXPECT_FALSE(ReadFileBounded(path + ".none", 10, &text));
  // A folder is refused by name, as by every reader (core/file_io.h CheckInputFileType).
  const std::string folder = ::testing::TempDir() + "/skytrack_yaml_bounded_folder";
  std::filesystem::create_directories(folder);
  EXPECT_EQ(skytrack::testing::ErrorOf([&] { ReadFileBounded(folder, 10, &text); }),
            folder + ": error: cannot read: is a directory (expected a file)");
  std::remove(path.c_str());
}

}  // namespace
}  // namespace skytrack::yaml
