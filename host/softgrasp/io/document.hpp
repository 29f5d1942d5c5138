#pragma once
// Input documents: one schema, two syntaxes. A file is read as JSON when its name ends in
// .json (or its first non-blank character is '{' and it parses as JSON), otherwise as YAML
// (yaml-cpp); both become one nlohmann::json tree that the schema readers walk, so the
// checks and their messages are the same whatever the syntax.

#include <nlohmann/json.hpp>
#include <string>

namespace softgrasp {

/// Reads and parses a file. Throws InputError (field "") naming the file and, when the parser
/// knows it, the line and column.
nlohmann::json load_document(const std::string& path);

/// Directory (with its trailing '/', or "" for the working directory) of the file that
/// load_document last read in this thread. File names inside a document (object.mesh.file)
/// are relative to it: resolve_document_path(name) prefixes it unless name is absolute.
const std::string& last_document_directory();
std::string resolve_document_path(const std::string& file);
/// Sets that directory for a document that came from no file (the Python API's dicts: their
/// relative file names are relative to the working directory, or to a directory it names).
void set_document_directory(const std::string& dir);

/// Parses text (YAML or JSON, decided as above with `name` standing for the file name).
nlohmann::json parse_document(const std::string& text, const std::string& name);

}  // namespace softgrasp
