#include "softgrasp/io/document.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "softgrasp/common/error.hpp"
#include "softgrasp/io/json_text.hpp"

namespace softgrasp {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// A plain (unquoted) YAML 1.2 core-schema scalar becomes null, bool, integer or float; a quoted
// one stays a string. yaml-cpp keeps every scalar as text, so we type it here.
nlohmann::json typed_scalar(const YAML::Node& n) {
  const std::string& s = n.Scalar();
  if (n.Tag() == "!") return s;  // quoted: always a string
  if (s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL") return nullptr;
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  if (s == ".inf" || s == ".Inf" || s == "+.inf") return std::numeric_limits<double>::infinity();
  if (s == "-.inf" || s == "-.Inf") return -std::numeric_limits<double>::infinity();
  const char* b = s.c_str();
  char* end = nullptr;
  errno = 0;
  const long long i = std::strtoll(b, &end, 10);
  if (end != b && *end == '\0' && errno == 0) return i;
  errno = 0;
  const double d = std::strtod(b, &end);
  // strtod also accepts "nan"/"inf" and hex; YAML's core schema does not: keep those as text.
  if (end != b && *end == '\0' && std::isfinite(d) && s.find_first_of("xXnN") == std::string::npos) return d;
  return s;
}

// Bounds of a YAML tree: aliases (*name) repeat what an anchor (&name) names, so nine lines
// can expand to 10^9 values (an alias bomb ran every command out of memory, issue 17 item 5);
// the depth bound is the JSON reader's (json_text.hpp).
constexpr size_t kMaxYamlValues = 200000;

struct YamlWalk {
  size_t values = 0;
};

nlohmann::json to_json(const YAML::Node& n, const std::string& path, int depth, YamlWalk& walk) {
  if (++walk.values > kMaxYamlValues)
    throw InputError(path, "the document expands to more than " + std::to_string(kMaxYamlValues) +
                               " values (aliases *name repeat what &name anchors: an alias bomb?)");
  if (depth > kMaxDocumentDepth)
    throw InputError(path, "nested more than " + std::to_string(kMaxDocumentDepth) + " levels deep (documents of this schema need fewer than 10)");
  switch (n.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined: return nullptr;
    case YAML::NodeType::Scalar: return typed_scalar(n);
    case YAML::NodeType::Sequence: {
      nlohmann::json a = nlohmann::json::array();
      size_t i = 0;
      for (const auto& e : n) a.push_back(to_json(e, path + "[" + std::to_string(i++) + "]", depth + 1, walk));
      return a;
    }
    case YAML::NodeType::Map: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& kv : n) {
        const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
        const std::string at = path.empty() ? key : path + "." + key;
        if (o.contains(key)) {
          std::ostringstream m;
          m << "duplicate key '" << key << "' at line " << kv.first.Mark().line + 1;
          throw InputError(at, m.str());
        }
        o[key] = to_json(kv.second, at, depth + 1, walk);
      }
      return o;
    }
  }
  return nullptr;
}

// An InputError of the tree walk, with the document's name after its message.
[[noreturn]] void rethrow_naming(const InputError& e, const std::string& name) {
  std::string msg = e.what();
  if (!e.field().empty()) msg = msg.substr(e.field().size() + 2);
  if (msg.find(name) != std::string::npos) throw e;
  throw InputError(e.field(), msg + " (in " + name + ")");
}

}  // namespace

nlohmann::json parse_document(const std::string& text, const std::string& name) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  const bool looks_json = first != std::string::npos && (text[first] == '{' || text[first] == '[');
  if (ends_with(name, ".json") || looks_json) {
    try {
      return parse_json_text(text);
    } catch (const InputError& e) {
      rethrow_naming(e, name);
    } catch (const nlohmann::json::parse_error& e) {
      if (ends_with(name, ".json")) throw InputError("", name + ": not valid JSON: " + e.what());
      // Not JSON after all: YAML flow style is a superset; fall through.
    }
  }
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) throw InputError("", name + ": expected a mapping of fields at the top level (object:, contacts:, loads:)");
    YamlWalk walk;
    return to_json(root, "", 0, walk);
  } catch (const InputError& e) {
    rethrow_naming(e, name);
  } catch (const YAML::Exception& e) {
    std::ostringstream m;
    m << name << ": not valid YAML at line " << e.mark.line + 1 << ", column " << e.mark.column + 1 << ": " << e.msg;
    throw InputError("", m.str());
  }
}

namespace {
std::string& last_document_directory_storage() {
  thread_local std::string dir;
  return dir;
}
}  // namespace

nlohmann::json load_document(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("", "cannot read '" + path + "': " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError("", "cannot read '" + path + "': read error");
  nlohmann::json doc = parse_document(ss.str(), path);
  const size_t slash = path.find_last_of('/');
  last_document_directory_storage() = slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
  return doc;
}

const std::string& last_document_directory() { return last_document_directory_storage(); }

void set_document_directory(const std::string& dir) {
  last_document_directory_storage() = dir.empty() || dir.back() == '/' ? dir : dir + "/";
}

std::string resolve_document_path(const std::string& file) {
  if (file.empty() || file[0] == '/') return file;
  return last_document_directory() + file;
}

}  // namespace softgrasp
