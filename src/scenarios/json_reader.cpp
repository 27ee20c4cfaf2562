// SPDX-License-Identifier: BSD-3-Clause
#include "json_reader.hpp"

#include <functional>
#include <set>
#include <sstream>
#include <utility>

namespace flinq::scenario_detail {

constexpr std::size_t kMaxListedProblems = 100;

// ---------------------------------------------------------------------------------------
// Message formatting

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string At(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

// A user string in quotes, shortened (at a UTF-8 boundary) so a huge value cannot flood
// the report.
std::string Quote(const std::string& text) {
  constexpr std::size_t kMaxChars = 40;
  if (text.size() <= kMaxChars) return "\"" + text + "\"";
  std::size_t end = kMaxChars;
  while (end > 0 && (static_cast<unsigned char>(text[end]) & 0xC0) == 0x80) --end;
  return "\"" + text.substr(0, end) + "...\"";
}

std::string List(const Names& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

std::string QuotedList(const Names& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + Quote(name);
  return out;
}

// "1 entry", "3 entries".
std::string Entries(std::size_t count) {
  return std::to_string(count) + (count == 1 ? " entry" : " entries");
}

// "a state", "an input".
std::string WithArticle(const std::string& word) {
  const bool vowel = !word.empty() && std::string("aeiou").find(word[0]) != std::string::npos;
  return (vowel ? "an " : "a ") + word;
}

std::string FormatNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// A JSON value as it appears in a message: scalars as written, containers by their type.
std::string Describe(const Json& value) {
  if (value.is_number_float()) return FormatNumber(value.get<double>());
  if (value.is_number() || value.is_boolean() || value.is_null()) return value.dump();
  if (value.is_string()) return Quote(value.get<std::string>());
  return value.type_name();
}

namespace {

// Optimal string alignment distance, so that a transposition ("wieght") is one edit.
std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

}  // namespace

// " (did you mean "x"? known: a, b)" or " (known: a, b)". A suggestion is made only when one
// known word is closest: "lane9" is as close to "lane1" as to "lane2".
std::string KnownList(const std::string& word, const Names& known) {
  constexpr std::size_t kMaxSuggestedLength = 64;  // longer words are not typos of ours
  std::size_t best = word.size() <= 4 ? 1 : 2;     // farther words are no suggestion
  std::vector<const std::string*> closest;
  if (word.size() <= kMaxSuggestedLength) {
    for (const std::string& candidate : known) {
      const std::size_t distance = EditDistance(word, candidate);
      if (distance > best) continue;
      if (distance < best) closest.clear();
      best = distance;
      closest.push_back(&candidate);
    }
  }
  const std::string hint = closest.size() == 1 ? "did you mean " + Quote(*closest[0]) + "? " : "";
  return " (" + hint + "known: " + List(known) + ")";
}

namespace {

// nlohmann's message without its "[json.exception.…] " prefix, and ASCII only: it may quote
// the offending (possibly ill-formed UTF-8) bytes.
std::string JsonMessage(const std::exception& error) {
  std::string message = error.what();
  const std::size_t prefix_end = message.find("] ");
  if (message.rfind("[json.exception.", 0) == 0 && prefix_end != std::string::npos) {
    message.erase(0, prefix_end + 2);
  }
  for (char& c : message) {
    if (static_cast<unsigned char>(c) >= 0x80) c = '?';
  }
  return message;
}

// A problem on one line: control characters of a user's key or value (a JSON "\n" decodes
// to a newline) are escaped, since a ScenarioError holds one problem per line.
std::string OneLine(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else {
      out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
    }
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Reader

std::string Reader::NameOf(const std::string& path) const {
  for (const auto& [renamed, name] : renames_) {
    if (path == renamed) return name;
  }
  return path;
}

void Reader::Throw() const {
  std::string text;
  const std::size_t listed = std::min(problems_.size(), kMaxListedProblems);
  for (std::size_t i = 0; i < listed; ++i) {
    text += (i == 0 ? "" : "\n") + source_ + ": " + OneLine(problems_[i]);
  }
  if (problems_.size() > listed) {
    text += "\n" + source_ + ": ... and " + std::to_string(problems_.size() - listed) +
            " more problems";
  }
  throw ScenarioError(text);
}

std::optional<Matrix> Reader::MatrixValue(const Json& value, const std::string& path, int rows,
                                          int cols) {
  const std::string shape =
      rows < 0 ? std::string("rows") : std::to_string(rows) + (rows == 1 ? " row" : " rows");
  if (!value.is_array() || value.empty() || (rows >= 0 && value.size() != std::size_t(rows))) {
    Fail(path, "must be a matrix (an array of " + shape + ", each an array of numbers), got " +
                   (value.is_array() ? "an array of " + Entries(value.size())
                                     : std::string(value.type_name())));
    return std::nullopt;
  }
  const std::size_t width = cols >= 0             ? std::size_t(cols)
                            : value[0].is_array() ? value[0].size()
                                                  : 0;
  Matrix matrix = Matrix::Zero(static_cast<int>(value.size()), static_cast<int>(width));
  bool ok = width > 0;
  if (!ok) Fail(At(path, 0), "must be a non-empty array of numbers (a row)");
  for (std::size_t i = 0; ok && i < value.size(); ++i) {
    const Json& row = value[i];
    if (!row.is_array() || row.size() != width) {
      Fail(At(path, i), "must be a row of " + Entries(width) + ", got " +
                            (row.is_array() ? "an array of " + Entries(row.size())
                                            : std::string(row.type_name())));
      ok = false;
      continue;
    }
    for (std::size_t j = 0; j < width; ++j) {
      const std::optional<double> entry = Number(row[j], At(At(path, i), j));
      if (entry) matrix(static_cast<int>(i), static_cast<int>(j)) = *entry;
      ok = ok && entry.has_value();
    }
  }
  if (!ok) return std::nullopt;
  return matrix;
}

// ---------------------------------------------------------------------------------------
// Parsing. JSON itself keeps only the last of repeated keys; a repeated key is a typo (or a
// forgotten edit) that must not be silently ignored, so the parser callback reports it.

namespace {

// Thrown by the parser callback to stop at the first level too deep.
struct TooDeep {
  std::string path;
};

class JsonPathTracker {
 public:
  explicit JsonPathTracker(Reader& reader) : reader_(reader) {}

  bool operator()(int /*depth*/, Json::parse_event_t event, Json& parsed) {
    using Event = Json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        if (stack_.size() >= static_cast<std::size_t>(kMaxJsonDepth)) throw TooDeep{CurrentPath()};
        stack_.push_back(Frame{event == Event::object_start, {}, {}, 0});
        break;
      case Event::object_end:
      case Event::array_end:
        if (!stack_.empty()) stack_.pop_back();
        NextEntry();
        break;
      case Event::key: {
        Frame& top = stack_.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second) {
          reader_.Fail(
              PathTo(stack_.size() - 1),
              "duplicate key " + Quote(top.key) + " (JSON would silently keep only the last one)");
        }
        break;
      }
      case Event::value:
        NextEntry();
        break;
    }
    return true;
  }

  // Path of the value being parsed (where the parser stopped, after an exception).
  std::string CurrentPath() const { return PathTo(stack_.size()); }

 private:
  // Only the last key or index of each level is kept, and paths are put together on demand,
  // so that deep nesting costs linear memory.
  struct Frame {
    bool is_object;
    std::set<std::string> keys;
    std::string key;    // of the entry being parsed
    std::size_t index;  // of the entry being parsed
  };

  void NextEntry() {
    if (!stack_.empty() && !stack_.back().is_object) ++stack_.back().index;
  }

  // Path of the container `depth` levels down (the root at 0).
  std::string PathTo(std::size_t depth) const {
    std::string path;
    for (std::size_t i = 0; i < depth && i < stack_.size(); ++i) {
      path = stack_[i].is_object ? Join(path, stack_[i].key) : At(path, stack_[i].index);
    }
    return path;
  }

  Reader& reader_;
  std::vector<Frame> stack_;
};

}  // namespace

Json ParseJson(const std::string& text, const std::string& source, Reader& reader) {
  JsonPathTracker tracker(reader);
  Json root;
  try {
    root = Json::parse(text, std::ref(tracker));
  } catch (const TooDeep& e) {
    throw ScenarioError(source + ": " + (e.path.empty() ? "top level" : OneLine(e.path)) +
                        ": nested deeper than " + std::to_string(kMaxJsonDepth) +
                        " levels (a scenario needs fewer than 10)");
  } catch (const Json::parse_error& e) {
    throw ScenarioError(source + ": invalid JSON: " + JsonMessage(e));
  } catch (const Json::exception& e) {
    // nlohmann rejects numbers beyond a double's range (e.g. 1e999) with no position; the
    // tracker knows where the parser was.
    const std::string path = tracker.CurrentPath();
    throw ScenarioError(source + ": " + (path.empty() ? "top level" : OneLine(path)) +
                        ": invalid JSON: " + JsonMessage(e) + " (numbers must be finite)");
  }
  if (!root.is_object()) {
    throw ScenarioError(source + ": top level: must be an object, got " +
                        std::string(root.type_name()));
  }
  return root;
}

}  // namespace flinq::scenario_detail
