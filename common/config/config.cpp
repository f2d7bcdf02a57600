// The non-template half of dcalnet::config: errors, the number format, documents and dotted
// paths, scalar parsing, map-key checks and the Markdown reference.
#include "config/config.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <set>
#include <sstream>

namespace dcalnet::config {

namespace fs = std::filesystem;

// ---- errors ----

std::string format_error(const std::string& file, int line, const std::string& key,
                         const std::optional<std::string>& value, const std::string& reason) {
  std::string s = file.empty() ? std::string("<config>") : file;
  if (line > 0) {
    s += ':';
    s += std::to_string(line);
  }
  s += ": ";
  if (!key.empty()) {
    s += key;
    if (value) s += " = '" + *value + "'";
    s += ": ";
  }
  return s + reason;
}

Error::Error(std::string file, int line, std::string key, std::optional<std::string> value,
             std::string reason)
    : std::runtime_error(format_error(file, line, key, value, reason)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      value_(value.value_or("")),
      has_value_(value.has_value()),
      reason_(std::move(reason)) {}

Error::Error(std::string reason) : std::runtime_error(reason), reason_(std::move(reason)) {}

// ---- numbers ----

std::string format_number(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  // Shortest round-trip digits in %g style: 0.0003 rather than 3e-04, 1e-05 rather than 0.00001.
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general);
  return std::string(buf, r.ptr);
}

// ---- node helpers ----

namespace {
void set_flow(YAML::Node n) {
  if (!n.IsMap() && !n.IsSequence()) return;
  n.SetStyle(YAML::EmitterStyle::Flow);
  if (n.IsSequence())
    for (auto c : n) set_flow(c);
  else
    for (auto kv : n) set_flow(kv.second);
}
}  // namespace

std::string node_text(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "null";
  if (n.IsScalar()) return n.Scalar();
  YAML::Node c = YAML::Clone(n);  // one line, whatever style the file used
  set_flow(c);
  YAML::Emitter e;
  e << c;
  return e.c_str();
}

int node_line(const YAML::Node& n) {
  if (!n.IsDefined()) return 0;
  const YAML::Mark m = n.Mark();
  return m.is_null() ? 0 : m.line + 1;
}

std::string join_key(const std::string& prefix, const std::string& key) {
  if (prefix.empty()) return key;
  if (key.empty()) return prefix;
  return prefix + "." + key;
}

// ---- paths ----

std::vector<PathStep> split_path(std::string_view path) {
  std::vector<PathStep> steps;
  auto bad = [&](const std::string& why) {
    throw Error("", 0, std::string(path), std::nullopt, "not a key path: " + why);
  };
  if (path.empty()) bad("empty");
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '[') {
      const auto close = path.find(']', i);
      if (close == std::string_view::npos) bad("'[' without ']'");
      long idx = -1;
      const auto* b = path.data() + i + 1;
      const auto* e = path.data() + close;
      const auto r = std::from_chars(b, e, idx);
      if (r.ec != std::errc() || r.ptr != e || idx < 0) bad("a list index must be a number >= 0");
      steps.push_back({"", idx});
      i = close + 1;
      if (i < path.size()) {
        if (path[i] == '.') ++i;
        else if (path[i] != '[') bad("expected '.' or '[' after ']'");
        if (i == path.size()) bad("ends with '.'");
      }
      continue;
    }
    const auto end = path.find_first_of(".[", i);
    const std::string key(path.substr(i, end == std::string_view::npos ? std::string_view::npos : end - i));
    if (key.empty()) bad("an empty key");
    steps.push_back({key, -1});
    if (end == std::string_view::npos) break;
    i = end;
    if (path[i] == '.') {
      ++i;
      if (i == path.size()) bad("ends with '.'");
    }
  }
  return steps;
}

// ---- documents ----

Document::Document() : root_(YAML::NodeType::Map) {}

Document::Document(const Document& other)
    : file_(other.file_), root_(YAML::Clone(other.root_)), overrides_(other.overrides_) {}

Document& Document::operator=(const Document& other) {
  if (this != &other) {
    file_ = other.file_;
    root_ = YAML::Clone(other.root_);
    overrides_ = other.overrides_;
  }
  return *this;
}

Document Document::parse(const std::string& text, const std::string& label) {
  Document d;
  d.file_ = label;
  try {
    d.root_ = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw Error(label, e.mark.line + 1, "", std::nullopt,
                "malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                    std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!d.root_.IsDefined() || d.root_.IsNull())
    throw Error(label, 0, "", std::nullopt, "empty file (write {} for all defaults)");
  return d;
}

Document Document::load(const fs::path& file) {
  const std::string label = file.string();
  std::error_code ec;
  if (!fs::exists(file, ec)) throw Error(label, 0, "", std::nullopt, "no such file");
  if (fs::is_directory(file, ec)) throw Error(label, 0, "", std::nullopt, "is a directory, not a file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(label, 0, "", std::nullopt, "cannot open the file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), label);
}

Document Document::from_node(const YAML::Node& node, const std::string& label) {
  Document d;
  d.file_ = label;
  d.root_ = node;
  return d;
}

fs::path Document::base_dir() const {
  if (file_.empty()) return {};
  std::error_code ec;
  fs::path abs = fs::absolute(fs::path(file_), ec);
  if (ec) abs = fs::path(file_);
  return abs.lexically_normal().parent_path();
}

YAML::Node Document::find(std::string_view path) const {
  const auto steps = split_path(path);
  YAML::Node cur = root_;
  for (const auto& s : steps) {
    YAML::Node next;
    if (s.index >= 0) {
      if (!cur.IsSequence() || static_cast<std::size_t>(s.index) >= cur.size())
        return YAML::Node(YAML::NodeType::Undefined);
      next.reset(cur[static_cast<std::size_t>(s.index)]);
    } else {
      if (!cur.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
      const YAML::Node& ccur = cur;  // the const operator[] never inserts
      const YAML::Node v = ccur[s.key];
      if (!v.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
      next.reset(v);
    }
    cur.reset(next);  // rebind, never assign: `cur = next` would overwrite the document's node
  }
  return cur;
}

namespace {
/// A copy of `n` with no position in any file: an override has no line to report.
YAML::Node without_marks(const YAML::Node& n) {
  if (n.IsScalar()) {
    YAML::Node s(n.Scalar());
    if (n.Tag() == "!") s.SetTag("!");  // a quoted string stays a string
    return s;
  }
  if (n.IsSequence()) {
    YAML::Node l(YAML::NodeType::Sequence);
    for (const auto& c : n) l.push_back(without_marks(c));
    return l;
  }
  if (n.IsMap()) {
    YAML::Node m(YAML::NodeType::Map);
    for (const auto& kv : n) m[kv.first.Scalar()] = without_marks(kv.second);
    return m;
  }
  return YAML::Node(YAML::NodeType::Null);
}
}  // namespace

void Document::set(std::string_view path, const std::string& yaml) {
  const auto steps = split_path(path);
  YAML::Node value;
  try {
    value = without_marks(YAML::Load(yaml));
  } catch (const YAML::ParserException& e) {
    throw Error(file_, 0, std::string(path), yaml, "not a YAML value: " + e.msg);
  }
  if (!root_.IsDefined() || root_.IsNull()) root_ = YAML::Node(YAML::NodeType::Map);
  YAML::Node cur = root_;
  std::string walked;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const auto& s = steps[i];
    const bool last = i + 1 == steps.size();
    if (s.index >= 0) {
      walked += '[';
      walked += std::to_string(s.index);
      walked += ']';
    } else {
      if (!walked.empty()) walked += '.';
      walked += s.key;
    }
    if (s.index >= 0) {
      if (!cur.IsSequence() || static_cast<std::size_t>(s.index) >= cur.size())
        throw Error(file_, node_line(cur), walked, yaml,
                    "cannot set: no such list entry (the list has " +
                        std::to_string(cur.IsSequence() ? cur.size() : 0) + ")");
      if (last) {
        cur[static_cast<std::size_t>(s.index)] = value;
      } else {
        YAML::Node next = cur[static_cast<std::size_t>(s.index)];
        cur.reset(next);
      }
      continue;
    }
    if (cur.IsNull()) cur = YAML::Node(YAML::NodeType::Map);  // `arm:` alone: becomes a map
    if (!cur.IsMap())
      throw Error(file_, node_line(cur), walked, node_text(cur), "cannot set a key below a value that is not a map");
    if (last) {
      cur[s.key] = value;
    } else {
      if (!cur[s.key].IsDefined() || cur[s.key].IsNull()) cur[s.key] = YAML::Node(YAML::NodeType::Map);
      YAML::Node next = cur[s.key];
      cur.reset(next);
    }
  }
  overrides_.emplace_back(path);
}

// ---- context ----

void Context::fail(const std::string& key, const YAML::Node& node, const std::string& reason) const {
  throw Error(file, node_line(node), key, node_text(node), reason);
}

void Context::fail_key(const std::string& key, const std::optional<std::string>& value,
                       const std::string& reason) const {
  if (doc) {
    YAML::Node n;
    try {
      n.reset(doc->find(key));
    } catch (const Error&) {
      n.reset(YAML::Node(YAML::NodeType::Undefined));  // an entry name no path can spell
    }
    if (n.IsDefined() && !n.IsNull()) fail(key, n, reason);
  }
  throw Error(file, 0, key, value, reason);
}

void Context::missing(const std::string& key, const YAML::Node& map, const std::string& reason) const {
  throw Error(file, node_line(map), key, std::nullopt, reason);
}

// ---- intervals and rules ----

bool Interval::contains(double v) const {
  if (std::isnan(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

namespace {
/// A bound as people write it: 1000000 rather than 1e+06 (whole numbers below 1e15), else as files.
std::string bound_text(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  return format_number(v);
}
}  // namespace

std::string Interval::text() const {
  const bool l = std::isfinite(lo), h = std::isfinite(hi);
  if (l && h)
    return std::string(lo_open ? "(" : "[") + bound_text(lo) + ", " + bound_text(hi) + (hi_open ? ")" : "]");
  if (l) return std::string(lo_open ? "> " : ">= ") + bound_text(lo);
  if (h) return std::string(hi_open ? "< " : "<= ") + bound_text(hi);
  return "";
}

std::string Rules::allowed_text() const {
  std::vector<std::string> parts;
  if (range.bounded()) parts.push_back(range.text());
  if (!sizes.empty()) {
    std::string s;
    for (std::size_t i = 0; i < sizes.size(); ++i)
      s += (i == 0 ? "" : (i + 1 == sizes.size() ? " or " : ", ")) + std::to_string(sizes[i]);
    parts.push_back(s + " entries");
  }
  if (non_empty) parts.push_back("not empty");
  if (!one_of.empty()) {
    std::string s;
    for (const auto& o : one_of) s += (s.empty() ? "" : " | ") + o;
    parts.push_back(s);
  }
  if (!text_rule_name.empty()) parts.push_back(text_rule_name);
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : "; ") + p;
  return out;
}

// ---- scalar parsing ----

namespace detail {

namespace {
bool is_plain(const YAML::Node& n) { return n.Tag() != "!"; }  // "!" marks a quoted scalar
}  // namespace

double parse_double(const YAML::Node& n, const Context& c, const std::string& key) {
  if (!n.IsScalar() || !is_plain(n)) c.fail(key, n, "expected a number");
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    c.fail(key, n, "expected a number");
  }
  if (!std::isfinite(v)) c.fail(key, n, "must be finite");
  return v;
}

std::int64_t parse_int(const YAML::Node& n, const Context& c, const std::string& key) {
  if (!n.IsScalar() || !is_plain(n)) c.fail(key, n, "expected an integer");
  const std::string& s = n.Scalar();
  std::int64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) c.fail(key, n, "expected an integer");
  return v;
}

std::uint64_t parse_uint(const YAML::Node& n, const Context& c, const std::string& key) {
  if (!n.IsScalar() || !is_plain(n)) c.fail(key, n, "expected a non-negative integer");
  const std::string& s = n.Scalar();
  std::uint64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
    c.fail(key, n, "expected a non-negative integer");
  return v;
}

bool parse_bool(const YAML::Node& n, const Context& c, const std::string& key) {
  // Only true/false: "yes"/"on" are YAML-1.1 relics that parsers read differently.
  if (n.IsScalar() && is_plain(n)) {
    if (n.Scalar() == "true") return true;
    if (n.Scalar() == "false") return false;
  }
  c.fail(key, n, "expected true or false");
}

std::string parse_string(const YAML::Node& n, const Context& c, const std::string& key) {
  if (!n.IsScalar()) c.fail(key, n, "expected a string");
  return n.Scalar();
}

std::optional<Problem> check_number(double v, const Rules& r) {
  if (!std::isfinite(v)) return Problem{-1, "must be finite", false};
  if (r.range.bounded() && !r.range.contains(v)) {
    const bool both = std::isfinite(r.range.lo) && std::isfinite(r.range.hi);
    return Problem{-1, (both ? "must be in " : "must be ") + r.range.text(), true};
  }
  return std::nullopt;
}

std::optional<Problem> check_string(const std::string& s, const Rules& r) {
  if (r.non_empty && s.empty()) return Problem{-1, "must not be empty", false};
  if (!r.one_of.empty() && std::find(r.one_of.begin(), r.one_of.end(), s) == r.one_of.end()) {
    std::string l;
    for (const auto& o : r.one_of) l += (l.empty() ? "" : " | ") + o;
    return Problem{-1, "must be one of " + l, false};
  }
  if (r.text_rule) {
    if (std::string why = r.text_rule(s); !why.empty()) return Problem{-1, why, false};
  }
  return std::nullopt;
}

std::optional<Problem> check_size(std::size_t n, const Rules& r) {
  if (r.non_empty && n == 0) return Problem{-1, "must not be empty", false};
  if (!r.sizes.empty() &&
      std::find(r.sizes.begin(), r.sizes.end(), static_cast<int>(n)) == r.sizes.end()) {
    std::string s;
    for (std::size_t i = 0; i < r.sizes.size(); ++i)
      s += (i == 0 ? "" : (i + 1 == r.sizes.size() ? " or " : ", ")) + std::to_string(r.sizes[i]);
    return Problem{-1, "expected " + s + " entries, got " + std::to_string(n), false};
  }
  return std::nullopt;
}

std::string quoted(const std::string& s) {
  YAML::Emitter e;
  e << YAML::DoubleQuoted << s;
  return e.c_str();
}

void emit_string(YAML::Emitter& e, const std::string& s) { e << YAML::DoubleQuoted << s; }

void check_map_keys(const YAML::Node& n, const Context& c, const std::string& prefix,
                    const MapKeys& keys, const std::string& what) {
  if (n.IsNull()) return;
  if (!n.IsMap()) {
    if (prefix.empty()) c.fail("", n, "expected " + what + " at the top level, got '" + node_text(n) + "'");
    c.fail(prefix, n, "expected " + what);
  }
  std::set<std::string> seen;
  for (auto it = n.begin(); it != n.end(); ++it) {
    if (!it->first.IsScalar()) c.fail(join_key(prefix, "?"), it->first, "keys must be plain names");
    const std::string k = it->first.Scalar();
    const YAML::Node v = it->second;  // a copy: *it is a temporary
    if (!seen.insert(k).second) c.fail(join_key(prefix, k), v, "key given twice");
    if (keys.open) continue;
    if (std::find(keys.names.begin(), keys.names.end(), k) == keys.names.end()) {
      std::string list;
      for (const auto& a : keys.names) list += (list.empty() ? "" : ", ") + a;
      c.fail(join_key(prefix, k), v, "unknown key (allowed here: " + list + ")");
    }
  }
}

}  // namespace detail

fs::path Codec<fs::path>::parse(const YAML::Node& n, const Context& c, const std::string& k) {
  const std::string s = detail::parse_string(n, c, k);
  if (s.empty()) return {};
  fs::path p(s);
  if (p.is_relative() && !c.base_dir.empty()) p = c.base_dir / p;
  return p.lexically_normal();
}

void Codec<fs::path>::emit(YAML::Emitter& e, const fs::path& v) {
  if (v.empty()) {
    detail::emit_string(e, "");
    return;
  }
  std::error_code ec;
  const fs::path a = fs::absolute(v, ec);
  detail::emit_string(e, (ec ? v : a).lexically_normal().string());
}

// ---- reference ----

namespace {
std::string cell(const std::string& s) {
  std::string o;
  for (char ch : s) {
    if (ch == '|') o += "\\|";
    else if (ch == '\n') o += ' ';
    else o += ch;
  }
  return o;
}
}  // namespace

std::string markdown_table(const std::vector<Row>& rows) {
  std::string s = "| key | type | default | allowed | meaning |\n| --- | --- | --- | --- | --- |\n";
  for (const auto& r : rows)
    s += "| `" + cell(r.key) + "` | " + cell(r.type) + " | " + cell(r.deflt) + " | " +
         cell(r.allowed) + " | " + cell(r.doc) + " |\n";
  return s;
}

const Kind& pick_kind(const std::vector<Kind>& kinds, const Document& doc) {
  int best = 0;
  std::vector<const Kind*> top;
  for (const auto& k : kinds) {
    const int s = k.score(doc);
    if (s > best) {
      best = s;
      top = {&k};
    } else if (s == best && s > 0) {
      top.push_back(&k);
    }
  }
  std::string names;
  for (const auto& k : kinds) names += (names.empty() ? "" : ", ") + k.name;
  if (top.empty())
    throw Error(doc.file(), 0, "", std::nullopt,
                "not a kind of configuration this project knows (" + names + "); name it with --kind");
  if (top.size() > 1) {
    std::string tied;
    for (const auto* k : top) tied += (tied.empty() ? "" : " or ") + k->name;
    throw Error(doc.file(), 0, "", std::nullopt, "could be a " + tied + " file; name it with --kind");
  }
  return *top.front();
}

std::string reference_document(const std::vector<Kind>& kinds, const std::string& preamble) {
  std::string s = preamble;
  for (const auto& k : kinds) {
    s += "\n<!-- kind: " + k.name + " -->\n## " + k.title + "\n\n";
    if (!k.where.empty()) s += "Files: " + k.where + ". `dcalnet check --kind " + k.name + " FILE`.\n\n";
    if (!k.about.empty()) s += k.about + "\n\n";
    s += k.reference();
  }
  return s;
}

}  // namespace dcalnet::config
