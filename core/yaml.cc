// The strict YAML reader: libyaml's event stream folded into a Node tree with an explicit stack
// (no recursion, so no input can exhaust the C++ stack), with the refusals listed in yaml.h.
#include "core/yaml.h"

#include <yaml.h>

#include <algorithm>
#include <climits>
#include <fstream>
#include <new>
#include <map>
#include <utility>

#include "core/error.h"
#include "core/file_io.h"

namespace skytrack::yaml {
namespace {

int ToInt(size_t x) { return x >= static_cast<size_t>(INT_MAX) ? INT_MAX : static_cast<int>(x); }

Mark ToMark(const yaml_mark_t& m) { return Mark{ToInt(m.line) + 1, ToInt(m.column) + 1}; }

// The place of byte `offset` (libyaml's reader errors give only that): 1-based line and column,
// the column counted in characters as libyaml's marks are.
Mark MarkAtOffset(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  Mark m{1, 1};
  for (size_t i = 0; i < offset; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++m.line;
      m.column = 1;
    } else if ((c & 0xC0) != 0x80) {
      ++m.column;
    }
  }
  return m;
}

// libyaml's words for the common mistakes, said as this program said them before it read YAML
// with libyaml (and as its tests assert); any other problem in libyaml's words with its context.
std::string Problem(const char* problem, const char* context) {
  static const std::pair<const char*, const char*> kWords[] = {
      {"mapping values are not allowed in this context", "illegal map value"},
      {"block sequence entries are not allowed in this context", "illegal block entry"},
      {"did not find expected key", "end of map not found"},
      {"did not find expected '-' indicator", "end of sequence not found"},
      {"did not find expected ',' or ']'", "end of sequence flow not found"},
      {"did not find expected ',' or '}'", "end of map flow not found"},
      {"found character that cannot start any token", "unknown token"},
      {"found unknown escape character", "unknown escape character"},
      {"found a tab character that violates indentation",
       "illegal tab when looking for indentation"},
      {"found unexpected end of stream", "illegal EOF in scalar"},
  };
  const std::string p = problem ? problem : "malformed input";
  for (const auto& [said_by_libyaml, said_here] : kWords)
    if (p == said_by_libyaml) return said_here;
  if (context && *context) return p + " " + context;
  return p;
}

bool IsNullText(const std::string& s) {
  return s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL";
}

// Owns a libyaml parser and the current event.
class EventReader final {
 public:
  EventReader(std::string_view text, std::string source_name)
      : text_(text), source_(std::move(source_name)) {
    if (!yaml_parser_initialize(&parser_)) throw std::bad_alloc();
    yaml_parser_set_input_string(&parser_, reinterpret_cast<const unsigned char*>(text.data()),
                                 text.size());
  }
  ~EventReader() {
    Release();
    yaml_parser_delete(&parser_);
  }
  EventReader(const EventReader&) = delete;
  EventReader& operator=(const EventReader&) = delete;

  // The next event (valid until the next call); a syntax error is thrown as an InputError.
  const yaml_event_t& Next() {
    Release();
    if (!yaml_parser_parse(&parser_, &event_)) ThrowSyntaxError();
    has_event_ = true;
    return event_;
  }

  [[noreturn]] void Fail(Mark at, const std::string& path, const std::string& value,
                         const std::string& rule) const {
    throw InputError(SourceLocation{source_, at.line, at.column}, path, value, rule);
  }

 private:
  void Release() {
    if (has_event_) yaml_event_delete(&event_);
    has_event_ = false;
  }

  [[noreturn]] void ThrowSyntaxError() const {
    if (parser_.error == YAML_MEMORY_ERROR) throw std::bad_alloc();
    if (parser_.error == YAML_READER_ERROR) {
      std::string rule = std::string("invalid YAML: ") +
                         (parser_.problem ? parser_.problem : "unreadable input");
      if (parser_.problem_value >= 0) {
        static const char kHex[] = "0123456789abcdef";
        const int v = parser_.problem_value;
        rule += " (byte 0x";
        if (v > 0xff) rule += std::string(1, kHex[(v >> 12) & 15]) + kHex[(v >> 8) & 15];
        rule += std::string(1, kHex[(v >> 4) & 15]) + kHex[v & 15];
        rule += ")";
      }
      Fail(MarkAtOffset(text_, parser_.problem_offset), "", "", rule);
    }
    Fail(ToMark(parser_.problem_mark), "", "",
         "invalid YAML: " + Problem(parser_.problem, parser_.context));
  }

  std::string_view text_;
  std::string source_;
  yaml_parser_t parser_{};
  yaml_event_t event_{};
  bool has_event_ = false;
};

// A collection being filled, with what its keys need for the duplicate check.
struct Open {
  Node* node;
  std::string path;
  std::map<std::string, int> key_lines;        // mappings: key -> line it was first given
  bool want_value = false;                         // mappings: the last event was a key
  std::string pending_key;                         // mappings: that key
  int duplicate_of_line = 0;                       // > 0: that key was given before, there
  Mark key_mark;
};

// Kind, mark and (for scalars) text of a node event.
Node NodeOf(const yaml_event_t& e) {
  Node n;
  n.mark = ToMark(e.start_mark);
  if (e.type == YAML_SEQUENCE_START_EVENT) {
    n.kind = Node::Kind::kSequence;
  } else if (e.type == YAML_MAPPING_START_EVENT) {
    n.kind = Node::Kind::kMapping;
  } else {
    const auto& s = e.data.scalar;
    std::string text(reinterpret_cast<const char*>(s.value), s.length);
    const bool plain = s.style == YAML_PLAIN_SCALAR_STYLE || s.style == YAML_ANY_SCALAR_STYLE;
    if (plain && IsNullText(text)) {
      n.kind = Node::Kind::kNull;
    } else {
      n.kind = Node::Kind::kScalar;
      n.scalar = std::move(text);
      n.quoted = !plain;
    }
  }
  return n;
}

// Anchors, aliases and tags: refused (a configuration needs none, and aliases are the way to
// make a small file expand into a huge tree).
void CheckPlainNode(const EventReader& r, const yaml_event_t& e) {
  const Mark at = ToMark(e.start_mark);
  const yaml_char_t* anchor = nullptr;
  const yaml_char_t* tag = nullptr;
  switch (e.type) {
    case YAML_ALIAS_EVENT:
      r.Fail(at, "", std::string("*") + reinterpret_cast<const char*>(e.data.alias.anchor),
             "aliases (*name) are not supported; write the value out");
    case YAML_SCALAR_EVENT:
      anchor = e.data.scalar.anchor;
      tag = e.data.scalar.tag;
      break;
    case YAML_SEQUENCE_START_EVENT:
      anchor = e.data.sequence_start.anchor;
      tag = e.data.sequence_start.tag;
      break;
    case YAML_MAPPING_START_EVENT:
      anchor = e.data.mapping_start.anchor;
      tag = e.data.mapping_start.tag;
      break;
    default:
      return;
  }
  if (anchor)
    r.Fail(at, "", std::string("&") + reinterpret_cast<const char*>(anchor),
           "anchors (&name) are not supported");
  if (tag)
    r.Fail(at, "", reinterpret_cast<const char*>(tag),
           "tags (!name, !!type) are not supported");
}

}  // namespace

const Node* Node::Find(std::string_view key) const {
  for (const Entry& e : entries)
    if (e.key.scalar == key) return &e.value;
  return nullptr;
}

std::string ChildPath(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

std::string IndexPath(const std::string& parent, size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

std::string Shown(const Node& n) {
  switch (n.kind) {
    case Node::Kind::kScalar: {
      // Long or multi-line text is cut so that the message stays one readable line.
      std::string text = n.scalar;
      const size_t cut = std::min(text.find('\n'), size_t{60});
      if (cut < text.size()) text = text.substr(0, cut) + "...";
      return n.quoted ? "\"" + text + "\"" : text;
    }
    case Node::Kind::kSequence:
      return "[...]";
    case Node::Kind::kMapping:
      return "{...}";
    case Node::Kind::kNull:
      return "null";
  }
  return "";
}

std::optional<Node> Parse(std::string_view text, const std::string& source_name,
                          const ParseLimits& limits) {
  if (text.size() > limits.max_bytes)
    throw InputError(source_name, "more than " + std::to_string(limits.max_bytes) +
                                      " bytes: too large for a YAML input file");
  EventReader reader(text, source_name);
  std::optional<Node> root;
  std::vector<Open> open;  // the chain of collections from the root to the one being filled
  int documents = 0;
  while (true) {
    const yaml_event_t& e = reader.Next();
    switch (e.type) {
      case YAML_STREAM_END_EVENT:
        return root;
      case YAML_DOCUMENT_START_EVENT:
        if (++documents > 1) {
          // Point at the second document's content, as a reader of the file would.
          const Mark at = ToMark(reader.Next().start_mark);
          reader.Fail(at, "", "", "a " + limits.file_kind + " holds exactly one YAML document");
        }
        continue;
      case YAML_SEQUENCE_END_EVENT:
      case YAML_MAPPING_END_EVENT:
        open.pop_back();
        continue;
      case YAML_SCALAR_EVENT:
      case YAML_SEQUENCE_START_EVENT:
      case YAML_MAPPING_START_EVENT:
      case YAML_ALIAS_EVENT:
        break;
      default:  // stream start, document end
        continue;
    }
    CheckPlainNode(reader, e);
    Node node = NodeOf(e);
    const bool collection = !node.IsNull() && !node.IsScalar();
    Node* placed = nullptr;
    std::string path;
    if (open.empty()) {
      root = std::move(node);
      placed = &*root;
    } else if (Open& parent = open.back(); parent.node->IsSequence()) {
      path = IndexPath(parent.path, parent.node->items.size());
      parent.node->items.push_back(std::move(node));
      placed = &parent.node->items.back();
    } else if (!parent.want_value) {
      // A key: a scalar, given once.
      if (!node.IsScalar())
        reader.Fail(node.mark, parent.path, Shown(node), "keys must be plain names");
      auto [it, first] = parent.key_lines.emplace(node.scalar, node.mark.line);
      parent.duplicate_of_line = first ? 0 : it->second;
      parent.pending_key = node.scalar;
      parent.key_mark = node.mark;
      parent.want_value = true;
      parent.node->entries.push_back(Entry{std::move(node), Node{}});
      continue;
    } else {
      path = ChildPath(parent.path, parent.pending_key);
      if (parent.duplicate_of_line > 0)
        reader.Fail(parent.key_mark, path, Shown(node),
                    "duplicate key (first given on line " +
                        std::to_string(parent.duplicate_of_line) + ")");
      parent.want_value = false;
      parent.node->entries.back().value = std::move(node);
      placed = &parent.node->entries.back().value;
    }
    if (collection) {
      if (static_cast<int>(open.size()) >= limits.max_depth)
        reader.Fail(placed->mark, path, "",
                    "lists and maps nested deeper than " + std::to_string(limits.max_depth) +
                        " levels");
      open.push_back(Open{placed, path, {}, false, {}, 0, {}});
    }
  }
}

bool ReadFileBounded(const std::string& path, size_t max_bytes, std::string* text) {
  CheckInputFileType(path);  // a folder, a named FIFO, a device: InputError naming the path
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  text->clear();
  const size_t want = max_bytes + 1;
  char buf[65536];
  while (text->size() < want && in) {
    in.read(buf, static_cast<std::streamsize>(std::min(sizeof buf, want - text->size())));
    text->append(buf, static_cast<size_t>(in.gcount()));
  }
  return !in.bad();
}

}  // namespace skytrack::yaml
