#pragma once
// A strict YAML reader for the program's input files (scenarios, tracker option files): exactly
// one document read into a tree of scalars, sequences and mappings, each node with the 1-based
// line and column where it starts. Built on libyaml (the reference parser, fuzzed upstream), which
// this header does not expose.
//
// What is refused, each as an InputError "FILE:LINE:COL: error: ...":
//   - malformed YAML ("invalid YAML: <what the parser found>");
//   - more than one document, anchors and aliases (&a, *a), tags (!t, !!str);
//   - duplicate keys in a mapping, keys that are not scalars (lists, maps, null);
//   - nesting deeper than ParseLimits::max_depth (stack safety of every reader above this);
//   - input longer than ParseLimits::max_bytes (only "FILE: error: ...": no position).
// Everything else is the caller's schema: this layer does not type scalars (numbers, booleans
// are text) except that a plain "", "~", "null", "Null" or "NULL" is a null node.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace skytrack::yaml {

// 1-based; 0 where unknown.
struct Mark {
  int line = 0;
  int column = 0;
};

struct Entry;

// One node of the document. A plain value type; children are owned.
struct Node {
  enum class Kind { kNull, kScalar, kSequence, kMapping };

  Kind kind = Kind::kNull;
  Mark mark;  // where it starts: its first character ('{', '[', a quote); a block list's first
              // '-', a block map's first key; an empty value: just after its key's ':'
  std::string scalar;          // kScalar: the text after unescaping and folding
  bool quoted = false;         // kScalar: written quoted or as a block scalar (| or >)
  std::vector<Node> items;     // kSequence, in file order
  std::vector<Entry> entries;  // kMapping, in file order; every key is a kScalar, all distinct

  bool IsNull() const { return kind == Kind::kNull; }
  bool IsScalar() const { return kind == Kind::kScalar; }
  bool IsSequence() const { return kind == Kind::kSequence; }
  bool IsMapping() const { return kind == Kind::kMapping; }
  // A scalar written without quotes: only these can be numbers, booleans or names.
  bool IsPlainScalar() const { return kind == Kind::kScalar && !quoted; }
  // The value of `key` in a mapping, or nullptr.
  const Node* Find(std::string_view key) const;
};

struct Entry {
  Node key;
  Node value;
};

struct ParseLimits {
  size_t max_bytes = size_t{1} << 20;  // 1 MiB: far above any hand-written configuration
  int max_depth = 64;                  // nested sequences and mappings
  // Names the kind of file in "a <file_kind> holds exactly one YAML document".
  std::string file_kind = "YAML file";
};

// Parses `text` (named `source_name` in messages). std::nullopt when it holds no document at all
// (empty, or only comments). Throws InputError as listed above.
std::optional<Node> Parse(std::string_view text, const std::string& source_name,
                          const ParseLimits& limits = {});

// Reads at most max_bytes + 1 bytes of `path` into *text (so that Parse reports a file that is
// too long without reading all of it). False when it cannot be opened; a folder, a named FIFO or a
// device throws InputError naming it (core/file_io.h CheckInputFileType, the rule of every reader).
bool ReadFileBounded(const std::string& path, size_t max_bytes, std::string* text);

// How a node shows in a message: scalars as written (quoted ones in double quotes, cut at the
// first newline or 60 characters with "..."), "[...]", "{...}", "null".
std::string Shown(const Node& node);

// Key paths in messages: the top level is ""; "a.b" for mapping keys, "a[3]" for list items.
std::string ChildPath(const std::string& parent, std::string_view key);
std::string IndexPath(const std::string& parent, size_t index);

}  // namespace skytrack::yaml
