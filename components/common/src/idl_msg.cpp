// IDL -> ROS 2 .msg (see idl_msg.hpp).
#include "edgefly/common/idl_msg.hpp"

#include <cctype>
#include <functional>
#include <set>
#include <stdexcept>

namespace edgefly::ros2 {
namespace {

struct Token {
  enum Kind { kIdent, kNumber, kPunct, kComment, kEnd } kind = kEnd;
  std::string text;
  int line = 0;
  bool own_line = false;  // comments: nothing but whitespace before it on its line
};

std::vector<Token> tokenize(const std::string& s, const std::string& file) {
  std::vector<Token> out;
  int line = 1;
  int last_token_line = 0;
  std::size_t i = 0;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(file + ":" + std::to_string(line) + ": " + what);
  };
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      ++i;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    if (c == '#') {  // preprocessor line (include guards, #include): fastddsgen's business, not the schema's
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    if (s.compare(i, 2, "//") == 0) {
      std::size_t end = s.find('\n', i);
      if (end == std::string::npos) end = s.size();
      std::string text = s.substr(i + 2, end - i - 2);
      text.erase(0, text.find_first_not_of(" \t"));
      text.erase(text.find_last_not_of(" \t\r") + 1);
      out.push_back({Token::kComment, text, line, last_token_line != line});
      i = end;
      continue;
    }
    if (s.compare(i, 2, "/*") == 0) {
      const std::size_t end = s.find("*/", i + 2);
      if (end == std::string::npos) fail("unterminated /* comment");
      for (std::size_t k = i; k < end; ++k) line += s[k] == '\n';
      i = end + 2;
      continue;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::string text;
      for (;;) {
        while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_')) text += s[i++];
        if (s.compare(i, 2, "::") == 0 && i + 2 < s.size() &&
            (std::isalpha(static_cast<unsigned char>(s[i + 2])) || s[i + 2] == '_')) {
          text += "::";
          i += 2;
          continue;
        }
        break;
      }
      out.push_back({Token::kIdent, text, line, false});
      last_token_line = line;
      continue;
    }
    if (std::isdigit(static_cast<unsigned char>(c))) {
      std::string text;
      while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) text += s[i++];
      out.push_back({Token::kNumber, text, line, false});
      last_token_line = line;
      continue;
    }
    if (std::string("{};<>,[]=-").find(c) != std::string::npos) {
      out.push_back({Token::kPunct, std::string(1, c), line, false});
      last_token_line = line;
      ++i;
      continue;
    }
    fail(std::string("unexpected character '") + c + "'");
  }
  out.push_back({Token::kEnd, "", line, false});
  return out;
}

bool ros_field_name(const std::string& n) {
  // rosidl: lower case, digits and single inner underscores, starting with a letter.
  if (n.empty() || !std::islower(static_cast<unsigned char>(n[0]))) return false;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const char c = n[i];
    if (!(std::islower(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) || c == '_'))
      return false;
    if (c == '_' && (i + 1 == n.size() || n[i + 1] == '_')) return false;
  }
  return true;
}

class Parser {
 public:
  Parser(std::vector<Token> tokens, std::string file) : t_(std::move(tokens)), file_(std::move(file)) {}

  std::vector<MsgDefinition> parse() {
    while (peek().kind != Token::kEnd) scope_item();
    return std::move(out_);
  }

 private:
  const Token& peek() const { return t_[pos_]; }
  const Token& next() { return t_[pos_++]; }
  [[noreturn]] void fail(const std::string& what) const {
    const Token& t = t_[pos_ < t_.size() ? pos_ : t_.size() - 1];
    throw std::runtime_error(file_ + ":" + std::to_string(t.line) + ": " + what + " (found '" +
                             (t.kind == Token::kEnd ? std::string("end of file") : t.text) + "')");
  }
  void expect(const std::string& punct) {
    if (peek().kind != Token::kPunct || peek().text != punct) fail("expected '" + punct + "'");
    ++pos_;
  }
  std::string ident(const std::string& what) {
    if (peek().kind != Token::kIdent) fail("expected " + what);
    return next().text;
  }
  std::uint64_t number(const std::string& what) {
    if (peek().kind != Token::kNumber) fail("expected " + what);
    return std::stoull(next().text);
  }

  // module | struct | a comment between them (kept for the next struct's header)
  void scope_item() {
    const Token& t = peek();
    if (t.kind == Token::kComment) {
      pending_comments_.push_back(next().text);
      return;
    }
    if (t.kind == Token::kIdent && t.text == "module") {
      ++pos_;
      modules_.push_back(ident("a module name"));
      expect("{");
      const std::string suffix = "_Constants";
      const std::string& m = modules_.back();
      if (m.size() > suffix.size() && m.compare(m.size() - suffix.size(), suffix.size(), suffix) == 0) {
        const std::string struct_name = m.substr(0, m.size() - suffix.size());
        modules_.pop_back();  // its constants belong to struct Name of the enclosing module
        constants_module(struct_name);
        return;
      }
      while (!(peek().kind == Token::kPunct && peek().text == "}")) {
        if (peek().kind == Token::kEnd) fail("module '" + modules_.back() + "' is not closed");
        scope_item();
      }
      expect("}");
      expect(";");
      modules_.pop_back();
      return;
    }
    if (t.kind == Token::kIdent && t.text == "struct") {
      ++pos_;
      structure();
      return;
    }
    fail("expected 'module' or 'struct' (edgefly's IDL subset: modules, structs, // comments)");
  }

  // module <Name>_Constants { const T NAME = N; ... };  (rosidl's spelling of a message's constants):
  // each becomes the .msg constant line "T NAME=N", at the top of struct Name's text (which must
  // follow in the same scope). Integer values only, as edgefly's constants are.
  void constants_module(const std::string& struct_name) {
    const std::string ros_type = ros_type_of(struct_name);
    std::string& text = constants_[ros_type];
    int last_line = -1;
    while (!(peek().kind == Token::kPunct && peek().text == "}")) {
      if (peek().kind == Token::kEnd) fail("module '" + struct_name + "_Constants' is not closed");
      if (peek().kind == Token::kComment) {
        const Token& c = next();
        if (!c.own_line && c.line == last_line && !text.empty()) {
          text.pop_back();
          text += "  # " + c.text + "\n";
        }
        continue;
      }
      if (ident("'const'") != "const") {
        --pos_;
        fail("expected 'const' in module " + struct_name + "_Constants");
      }
      std::string seq, dep;
      const std::string type_name = this->type(seq, dep);
      if (!seq.empty() || !dep.empty()) fail("a constant must have a primitive type");
      const std::string name = ident("a constant name");
      expect("=");
      std::string value;
      if (peek().kind == Token::kPunct && peek().text == "-") {
        ++pos_;
        value = "-";
      }
      value += std::to_string(number("an integer constant value"));
      last_line = peek().line;
      expect(";");
      text += type_name + " " + name + "=" + value + "\n";
    }
    expect("}");
    expect(";");
  }

  // "pkg::msg::Name" (or "Name" in the current module) -> "pkg/msg/Name"
  std::string ros_type_of(const std::string& scoped) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    for (std::size_t p; (p = scoped.find("::", start)) != std::string::npos; start = p + 2)
      parts.push_back(scoped.substr(start, p - start));
    parts.push_back(scoped.substr(start));
    if (parts.size() == 1) {
      parts.insert(parts.begin(), modules_.begin(), modules_.end());
    }
    if (parts.size() != 3 || parts[1] != "msg")
      fail("type '" + scoped + "' is not in a ROS 2 package module pkg::msg (as ROS 2 names messages)");
    return parts[0] + "/msg/" + parts[2];
  }

  // One type: returns the .msg spelling of the element type; sets `sequence_suffix` for sequences and
  // `dep` for struct types.
  std::string type(std::string& sequence_suffix, std::string& dep) {
    const std::string w = ident("a type");
    if (w == "sequence") {
      expect("<");
      std::string inner_suffix;
      std::string t = type(inner_suffix, dep);
      if (!inner_suffix.empty()) fail("a sequence of sequences has no ROS 2 .msg form");
      if (peek().kind == Token::kPunct && peek().text == ",") {
        ++pos_;
        sequence_suffix = "[<=" + std::to_string(number("a sequence bound")) + "]";
      } else {
        sequence_suffix = "[]";
      }
      expect(">");
      return t;
    }
    if (w == "string") {
      if (peek().kind == Token::kPunct && peek().text == "<") {
        ++pos_;
        const auto bound = number("a string bound");
        expect(">");
        return "string<=" + std::to_string(bound);
      }
      return "string";
    }
    if (w == "unsigned") {
      const std::string v = ident("short or long after 'unsigned'");
      if (v == "short") return "uint16";
      if (v == "long") {
        if (peek().kind == Token::kIdent && peek().text == "long") {
          ++pos_;
          return "uint64";
        }
        return "uint32";
      }
      --pos_;
      fail("expected short or long after 'unsigned'");
    }
    if (w == "long") {
      if (peek().kind == Token::kIdent && peek().text == "long") {
        ++pos_;
        return "int64";
      }
      if (peek().kind == Token::kIdent && peek().text == "double") fail("long double has no ROS 2 .msg type");
      return "int32";
    }
    static const std::map<std::string, std::string> simple = {
        {"short", "int16"},  {"double", "float64"}, {"float", "float32"}, {"boolean", "bool"},
        // octet is how rosidl spells .msg byte/uint8 in IDL; uint8 is what plots and decoders expect.
        {"octet", "uint8"},  {"char", "char"},      {"int8", "int8"},     {"uint8", "uint8"},
        {"int16", "int16"},  {"uint16", "uint16"},  {"int32", "int32"},   {"uint32", "uint32"},
        {"int64", "int64"},  {"uint64", "uint64"},  {"wstring", "wstring"}};
    if (auto it = simple.find(w); it != simple.end()) return it->second;
    static const std::set<std::string> unsupported = {"any", "fixed", "long double", "wchar", "map", "union",
                                                      "enum", "typedef", "const"};
    if (unsupported.count(w)) {
      --pos_;
      fail("IDL '" + w + "' is outside edgefly's IDL subset");
    }
    dep = ros_type_of(w);
    const auto slash = dep.find('/');
    return dep.substr(0, slash) + "/" + dep.substr(dep.rfind('/') + 1);  // .msg spelling: pkg/Name
  }

  void structure() {
    MsgDefinition def;
    const std::string name = ident("a struct name");
    def.ros_type = ros_type_of(name);
    for (const auto& c : pending_comments_) def.text += c.empty() ? "#\n" : "# " + c + "\n";
    pending_comments_.clear();
    if (auto it = constants_.find(def.ros_type); it != constants_.end()) def.text += it->second;
    expect("{");
    bool last_was_member = false;
    int last_member_line = -1;
    std::set<std::string> names, deps;
    while (!(peek().kind == Token::kPunct && peek().text == "}")) {
      if (peek().kind == Token::kEnd) fail("struct '" + name + "' is not closed");
      if (peek().kind == Token::kComment) {
        const Token& c = next();
        if (last_was_member && !c.own_line && c.line == last_member_line) {
          def.text.pop_back();  // the member's '\n'
          def.text += "  # " + c.text + "\n";
        } else {
          def.text += c.text.empty() ? "#\n" : "# " + c.text + "\n";
        }
        last_was_member = false;
        continue;
      }
      std::string seq, dep;
      std::string t = type(seq, dep);
      const std::string field = ident("a member name");
      if (!ros_field_name(field))
        fail("member '" + field + "' is not a ROS 2 field name (lower case, digits, single inner underscores)");
      if (!names.insert(field).second) fail("member '" + field + "' declared twice");
      std::string array;
      if (peek().kind == Token::kPunct && peek().text == "[") {
        ++pos_;
        if (!seq.empty()) fail("an array of sequences has no ROS 2 .msg form");
        array = "[" + std::to_string(number("an array length")) + "]";
        expect("]");
        if (peek().kind == Token::kPunct && peek().text == "[") fail("multi-dimensional arrays have no ROS 2 .msg form");
      }
      last_member_line = peek().line;
      expect(";");
      def.text += t + seq + array + " " + field + "\n";
      if (!dep.empty() && deps.insert(dep).second) def.depends.push_back(dep);
      last_was_member = true;
    }
    expect("}");
    expect(";");
    if (names.empty()) fail("struct '" + name + "' has no members (ROS 2 messages need at least one field)");
    out_.push_back(std::move(def));
  }

  std::vector<Token> t_;
  std::string file_;
  std::size_t pos_ = 0;
  std::vector<std::string> modules_;
  std::vector<std::string> pending_comments_;
  std::map<std::string, std::string> constants_;  // ros_type -> its constant lines
  std::vector<MsgDefinition> out_;
};

}  // namespace

std::vector<MsgDefinition> parse_idl(const std::string& idl_text, const std::string& file_name) {
  return Parser(tokenize(idl_text, file_name), file_name).parse();
}

std::string complete_definition(const std::string& ros_type, const std::map<std::string, MsgDefinition>& all) {
  const auto root = all.find(ros_type);
  if (root == all.end()) throw std::runtime_error("no IDL struct for " + ros_type);
  std::string out = root->second.text;
  std::set<std::string> done{ros_type};
  std::function<void(const MsgDefinition&)> visit = [&](const MsgDefinition& d) {
    for (const auto& dep : d.depends) {
      if (!done.insert(dep).second) continue;
      const auto it = all.find(dep);
      if (it == all.end()) throw std::runtime_error(d.ros_type + " uses " + dep + ", which no IDL file defines");
      // "MSG: pkg/Name", spelled as the field types spell it (rosbag2_storage_mcap writes the field's
      // spelling; Foxglove's parser matches the two exactly).
      out += std::string(80, '=') + "\nMSG: " + dep.substr(0, dep.find('/')) + "/" + dep.substr(dep.rfind('/') + 1) +
             "\n" + it->second.text;
      visit(it->second);
    }
  };
  visit(root->second);
  return out;
}

}  // namespace edgefly::ros2
